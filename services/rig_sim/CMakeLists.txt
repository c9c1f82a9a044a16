# rig_sim: the physical rig as a simulation (Box2D pit via rockex_sim) at the
# rig's real interfaces. rockex_rig_sim_core is the DDS-free logic (lock-step
# setpoints, ground truth, mocap frame scheduling/noise, resets), unit-tested
# in tests/unit/rig_sim.
rockex_library(NAME rockex_rig_sim_core
  SOURCES mocap_stream.cc rig_core.cc
  DEPS rockex_sim rockex_natnet rockex_rig)

rockex_executable(NAME rockex-rig_sim SOURCES main.cc
  DEPS rockex_rig_sim_core rockex_dds rockex_util rockex_idl CycloneDDS::ddsc spdlog::spdlog)
