# The UR backend (services/arm_driver, rockex_arm_ur) against a fake UR
# controller written from the RTDE guide (fake_ur_controller.*): real TCP
# sockets on 127.0.0.1, the driver core and its servo loop in process.
rockex_test(NAME ur_rtde_backend_test SOURCES ur_rtde_backend_test.cc fake_ur_controller.cc
  DEPS rockex_arm_ur LABELS integration TIMEOUT 120)
