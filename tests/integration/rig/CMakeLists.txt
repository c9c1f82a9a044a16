# Rig services across real processes over DDS on loopback: rockex-arm_driver
# (loopback backend) and rockex-mocap_bridge (NatNet over UDP to 127.0.0.1).
rockex_test(NAME rig_integration_test SOURCES rig_integration_test.cc
  DEPS rockex_dds rockex_natnet rockex_test_support
  LABELS integration TIMEOUT 120)
foreach(_bin rockex-arm_driver rockex-mocap_bridge)
  if(TARGET ${_bin})
    add_dependencies(rig_integration_test ${_bin})
  endif()
endforeach()
