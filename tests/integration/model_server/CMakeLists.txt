# The model server across processes.
add_executable(rockex-model-peer model_peer.cc)
target_link_libraries(rockex-model-peer PRIVATE rockex_model_client rockex_rig rockex_util)
target_compile_options(rockex-model-peer PRIVATE ${ROCKEX_WARNINGS})
set_target_properties(rockex-model-peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

rockex_test(NAME model_server_integration_test SOURCES model_server_test.cc
  DEPS rockex_rig rockex_test_support nlohmann_json::nlohmann_json LABELS integration TIMEOUT 400)
add_dependencies(model_server_integration_test rockex-model-peer rockex rockex-model_server)
