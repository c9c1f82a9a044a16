# DDS layer integration tests: real processes over DDS on loopback.
add_library(rockex_dds_patterns STATIC patterns.cc)
target_link_libraries(rockex_dds_patterns PUBLIC rockex_dds rockex_dds_echo)
target_include_directories(rockex_dds_patterns PUBLIC ${CMAKE_SOURCE_DIR}/common ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(rockex_dds_patterns PRIVATE ${ROCKEX_WARNINGS})

add_executable(rockex-dds-peer peer.cc)
target_link_libraries(rockex-dds-peer PRIVATE rockex_dds_patterns rockex_util)
target_compile_options(rockex-dds-peer PRIVATE ${ROCKEX_WARNINGS})
set_target_properties(rockex-dds-peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

rockex_test(NAME dds_integration_test SOURCES dds_integration_test.cc
  DEPS rockex_dds_patterns rockex_test_support nlohmann_json::nlohmann_json
  LABELS integration TIMEOUT 300)
add_dependencies(dds_integration_test rockex-dds-peer rockex)
