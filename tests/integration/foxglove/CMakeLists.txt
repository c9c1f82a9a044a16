# rockex-foxglove_bridge on a live simulated rig (rockex-rig_sim,
# rockex-arm_driver, rockex-mocap_bridge as processes over DDS), read by the
# official Foxglove client library (npm @foxglove/ws-protocol in tests/js);
# rockex-recorder --with-scene beside it, its file read by @mcap/core.
rockex_test(NAME foxglove_bridge_integration_test SOURCES foxglove_bridge_test.cc
  DEPS rockex_rig_harness rockex_dds rockex_test_support nlohmann_json::nlohmann_json
  LABELS "integration;foxglove" TIMEOUT 400)
target_compile_definitions(foxglove_bridge_integration_test PRIVATE ROCKEX_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Without node the test skips (GTEST_SKIP): ctest reports it as skipped, not passed.
set_tests_properties(foxglove_bridge_integration_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
foreach(_bin rockex-rig_sim rockex-arm_driver rockex-mocap_bridge rockex-foxglove_bridge rockex-recorder)
  if(TARGET ${_bin})
    add_dependencies(foxglove_bridge_integration_test ${_bin})
  endif()
endforeach()
