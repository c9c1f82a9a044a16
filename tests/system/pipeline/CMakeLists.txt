# The training-data pipeline across processes: the recorder's crash safety
# (label integration) and collect -> recordings -> dataset on the simulated
# rig (label system).
rockex_executable(NAME pipeline_pose_publisher SOURCES pose_publisher.cc
  DEPS rockex_dds rockex_util rockex_idl CycloneDDS::ddsc)
set_target_properties(pipeline_pose_publisher PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

rockex_test(NAME pipeline_recorder_crash_test SOURCES recorder_crash_test.cc
  DEPS rockex_test_support rockex_recording rockex_dds rockex_idl LABELS integration TIMEOUT 120)
add_dependencies(pipeline_recorder_crash_test pipeline_pose_publisher rockex-recorder)

rockex_test(NAME pipeline_collect_system_test SOURCES collect_system_test.cc
  DEPS rockex_test_support rockex_cli_core rockex_recording rockex_dds rockex_idl nlohmann_json::nlohmann_json
  LABELS system TIMEOUT 900)
target_compile_definitions(pipeline_collect_system_test PRIVATE ROCKEX_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
