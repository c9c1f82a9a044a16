# The control loop across real processes (model_server, estimator, optimizer, arm_driver loopback).
if(TARGET rockex-estimator AND TARGET rockex-optimizer AND TARGET rockex-model_server AND TARGET rockex-arm_driver)
  rockex_test(NAME control_loop_integration_test SOURCES control_loop_test.cc
    DEPS rockex_dds rockex_gp rockex_test_support
    LABELS integration TIMEOUT 180)
  add_dependencies(control_loop_integration_test rockex-estimator rockex-optimizer rockex-model_server rockex-arm_driver)
endif()
