# README.md's commands against the built binaries (issue 17): every command
# line's binary, subcommand and flags exist (--help), and the quick ones of
# "The command-line tool" run as written (help, topics, echo, train/model-info/
# predict on a tiny model the test trains). About 15 s. A script, so it is
# registered with add_test directly, with rockex_test's environment.
add_test(NAME readme_commands_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands_test.py
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(readme_commands_test PROPERTIES LABELS integration TIMEOUT 120
  ENVIRONMENT "ROCKEX_BIN=${CMAKE_BINARY_DIR}/bin;ROCKEX_SOURCE=${CMAKE_SOURCE_DIR}")
