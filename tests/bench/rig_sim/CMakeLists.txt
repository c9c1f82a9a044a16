# rig_sim's real-time factor, in process and end to end through DDS with the
# arm driver (run by hand: build-*/bench/rig_lockstep_bench).
if(TARGET rockex_rig_harness)
  rockex_bench(NAME rig_lockstep_bench SOURCES rig_lockstep_bench.cc
    DEPS rockex_rig_sim_core rockex_rig_harness)
  foreach(_bin rockex-rig_sim rockex-arm_driver)
    if(TARGET ${_bin})
      add_dependencies(rig_lockstep_bench ${_bin})
    endif()
  endforeach()
endif()
