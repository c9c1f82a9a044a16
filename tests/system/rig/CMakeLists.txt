# The simulated rig end to end (rockex-rig_sim + rockex-arm_driver + rockex-mocap_bridge
# as processes over DDS and UDP). rockex_rig_harness is shared with tests/bench/rig_sim.
add_library(rockex_rig_harness STATIC rig_harness.cc)
target_include_directories(rockex_rig_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rockex_rig_harness PUBLIC rockex_dds rockex_test_support)
target_compile_options(rockex_rig_harness PRIVATE ${ROCKEX_WARNINGS})

rockex_test(NAME rig_system_test SOURCES rig_system_test.cc
  DEPS rockex_rig_harness LABELS system TIMEOUT 300)
foreach(_bin rockex-rig_sim rockex-arm_driver rockex-mocap_bridge)
  if(TARGET ${_bin})
    add_dependencies(rig_system_test ${_bin})
  endif()
endforeach()
