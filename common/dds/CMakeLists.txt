# common/dds: RAII C++ over the Cyclone DDS C API, named QoS, rpc.
rockex_library(NAME rockex_dds
  SOURCES error.cc entity.cc qos.cc participant.cc endpoint.cc waitset.cc listener.cc rpc_common.cc rpc_client.cc rpc_server.cc
    json.cc catalog.cc raw.cc
    rig_convert.cc
  DEPS rockex_util rockex_security rockex_rig rockex_idl CycloneDDS::ddsc spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)

# The test-only Echo rpc types (dds/echo_types.h): linked by the rpc tests and
# `rockex bench-rpc`, never by a service.
rockex_library(NAME rockex_dds_echo SOURCES echo_types.cc DEPS rockex_dds rockex_idl_test nlohmann_json::nlohmann_json)
