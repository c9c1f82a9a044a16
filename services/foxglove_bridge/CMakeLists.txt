# foxglove_bridge: rigs live in Foxglove over the Foxglove WebSocket protocol
# (Boost.Beast, header-only from Debian's libboost-dev). rockex_foxglove_bridge
# is the network-free logic, unit-tested in tests/unit/foxglove_bridge.
find_package(Boost 1.74 REQUIRED)
rockex_library(NAME rockex_foxglove_bridge SOURCES protocol.cc bridge_core.cc rig_feed.cc
  DEPS rockex_scene rockex_rig_schema nlohmann_json::nlohmann_json Threads::Threads)
rockex_executable(NAME rockex-foxglove_bridge SOURCES main.cc ws_server.cc
  DEPS rockex_foxglove_bridge rockex_dds rockex_util Boost::headers CycloneDDS::ddsc spdlog::spdlog Threads::Threads)
