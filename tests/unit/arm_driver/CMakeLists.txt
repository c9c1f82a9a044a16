# Unit tests of the arm driver's logic (rockex_arm_core): no network.
rockex_test(NAME arm_driver_trajectory_test SOURCES trajectory_test.cc DEPS rockex_arm_core)
rockex_test(NAME arm_driver_core_test SOURCES arm_driver_core_test.cc DEPS rockex_arm_core)
rockex_test(NAME arm_driver_ur_config_test SOURCES ur_config_test.cc DEPS rockex_arm_ur)
