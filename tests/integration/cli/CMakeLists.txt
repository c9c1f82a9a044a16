# What the command-line binaries say to a user (issue 17), each run as a real
# process: a misspelt subcommand, errors quoting huge or binary input, a
# directory given as a file, `mcap info` stamps, the mocap bridge's
# calibration line. About 5 s.
rockex_test(NAME cli_messages_test SOURCES cli_messages_test.cc
  DEPS rockex_test_support rockex_recording rockex_rig LABELS integration TIMEOUT 120)
add_dependencies(cli_messages_test rockex rockex-mocap_bridge)
