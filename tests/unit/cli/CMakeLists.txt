# Unit tests of the CLI's network-free logic (rockex_cli_core).
if(TARGET rockex_cli_core)
  rockex_test(NAME cli_collect_plan_test SOURCES collect_plan_test.cc DEPS rockex_cli_core)
  rockex_test(NAME cli_dataset_extract_test SOURCES dataset_extract_test.cc DEPS rockex_cli_core)
  rockex_test(NAME cli_lambda_study_test SOURCES lambda_study_test.cc DEPS rockex_cli_core)
endif()
# SelfPath / SelfExecutable (rockex_cli_rig): a copy of the test binary that
# deletes its own file, as a rebuild does to a running `reproduce`.
rockex_test(NAME cli_self_path_test SOURCES self_path_test.cc DEPS rockex_cli_rig rockex_util)
