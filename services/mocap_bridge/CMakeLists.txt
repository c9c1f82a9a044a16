# mocap_bridge: NatNet frames (UDP) -> RockPose (DDS).
# rockex_mocap_core is the DDS-free logic (parse, pick the body, calibrate,
# flag lost tracking, count errors), unit-tested in tests/unit/natnet.
rockex_library(NAME rockex_mocap_core
  SOURCES bridge_core.cc
  DEPS rockex_natnet rockex_rig)

# The service: UdpReceiver -> BridgeCore -> RockPose writer.
rockex_executable(NAME rockex-mocap_bridge SOURCES main.cc
  DEPS rockex_mocap_core rockex_dds rockex_util rockex_idl CycloneDDS::ddsc spdlog::spdlog)
