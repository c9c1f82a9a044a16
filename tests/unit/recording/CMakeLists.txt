# Unit tests of rockex_recording, and the reference check against the npm MCAP libraries.
rockex_test(NAME recording_crc32_test SOURCES crc32_test.cc DEPS rockex_recording)
rockex_test(NAME recording_path_test SOURCES recording_path_test.cc DEPS rockex_recording)
rockex_test(NAME recording_mcap_writer_test SOURCES mcap_writer_test.cc DEPS rockex_recording)
rockex_test(NAME recording_mcap_validate_test SOURCES mcap_validate_test.cc DEPS rockex_recording)
rockex_test(NAME recording_mcap_recover_test SOURCES mcap_recover_test.cc DEPS rockex_recording)
rockex_test(NAME recording_mcap_npm_reference_test SOURCES mcap_npm_reference_test.cc
  DEPS rockex_recording rockex_idl rockex_idl_text nlohmann_json::nlohmann_json LABELS integration TIMEOUT 180)
target_compile_definitions(recording_mcap_npm_reference_test PRIVATE ROCKEX_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rockex_test(NAME recording_rotating_writer_test SOURCES rotating_writer_test.cc DEPS rockex_recording)
# Without node the test skips (GTEST_SKIP): make ctest report it as skipped, not passed.
set_tests_properties(recording_mcap_npm_reference_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
rockex_test(NAME recording_stamp_text_test SOURCES stamp_text_test.cc DEPS rockex_recording)
