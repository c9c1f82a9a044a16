# common/dds: RAII C++ over the Cyclone DDS C API, named QoS, rpc.
rockex_library(NAME rockex_dds
  SOURCES error.cc entity.cc qos.cc participant.cc endpoint.cc waitset.cc rpc.cc json.cc catalog.cc raw.cc
  DEPS rockex_util rockex_idl CycloneDDS::ddsc spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
