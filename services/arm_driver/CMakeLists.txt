# arm_driver: BucketCommand -> servo setpoints (rig_sim or a real arm) -> BucketState.
# rockex_arm_core is the DDS-free logic (trajectory, command policy, watchdog,
# loopback backend), unit-tested in tests/unit/arm_driver.
rockex_library(NAME rockex_arm_core
  SOURCES trajectory.cc arm_driver_core.cc loopback_backend.cc
  DEPS rockex_rig)

rockex_executable(NAME rockex-arm_driver SOURCES main.cc sim_backend.cc
  DEPS rockex_arm_core rockex_dds rockex_util rockex_idl CycloneDDS::ddsc spdlog::spdlog)
