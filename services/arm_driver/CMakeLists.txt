# arm_driver: BucketCommand -> servo setpoints (rig_sim or a real arm) -> BucketState.
# rockex_arm_core is the DDS-free logic (trajectory, command policy, watchdog,
# loopback backend), unit-tested in tests/unit/arm_driver. rockex_arm_ur is the
# Universal Robots backend (RTDE, config and frames), tested against the fake
# controller in tests/fakes.
rockex_library(NAME rockex_arm_core
  SOURCES trajectory.cc arm_driver_core.cc loopback_backend.cc servo_loop.cc
  DEPS rockex_rig)

rockex_library(NAME rockex_arm_ur
  SOURCES ur_config.cc ur_rtde_backend.cc
  DEPS rockex_arm_core rockex_rtde Eigen3::Eigen nlohmann_json::nlohmann_json)

rockex_executable(NAME rockex-arm_driver SOURCES main.cc sim_backend.cc
  DEPS rockex_arm_core rockex_arm_ur rockex_dds rockex_util rockex_idl CycloneDDS::ddsc spdlog::spdlog)
