# rockex-mocap_bridge (the binary) against a generated Motive in the test
# process: the command channel, unicast and multicast, NatNet 3.1/4.0/4.1,
# RockPose over DDS; and its silence diagnostics. Plus `rockex calibrate`.
rockex_test(NAME mocap_motive_test SOURCES mocap_motive_test.cc
  DEPS rockex_dds rockex_natnet rockex_test_support LABELS integration TIMEOUT 120)
foreach(_bin rockex-mocap_bridge rockex)
  if(TARGET ${_bin})
    add_dependencies(mocap_motive_test ${_bin})
  endif()
endforeach()
