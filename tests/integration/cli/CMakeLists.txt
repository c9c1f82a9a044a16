# What the command-line binaries say to a user (issue 17), each run as a real
# process: a misspelt subcommand, errors quoting huge or binary input, a
# directory given as a file, `mcap info` stamps, the mocap bridge's
# calibration line. About 5 s.
rockex_test(NAME cli_messages_test SOURCES cli_messages_test.cc
  DEPS rockex_test_support rockex_recording rockex_rig LABELS integration TIMEOUT 120)
add_dependencies(cli_messages_test rockex rockex-mocap_bridge)

# cli::RigStack and cli::RigSession driving a real simulated rig (rig_sim
# --small, arm_driver, mocap_bridge, recorder as processes). A few seconds.
if(TARGET rockex_cli_rig AND TARGET rockex_dds)
  rockex_test(NAME cli_rig_session_test SOURCES rig_session_test.cc
    DEPS rockex_cli_rig rockex_test_support LABELS integration TIMEOUT 300)
  add_dependencies(cli_rig_session_test rockex-rig_sim rockex-arm_driver rockex-mocap_bridge rockex-recorder)
endif()
