# Estimator and control step times, local GP vs through rockex-model_server.
if(TARGET rockex_model_client AND TARGET rockex_optimizer_core AND TARGET rockex_test_support)
  rockex_bench(NAME estimator_bench SOURCES estimator_bench.cc
    DEPS rockex_estimator_core rockex_optimizer_core rockex_model_client rockex_gp rockex_test_support)
  target_include_directories(estimator_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/support)
endif()
