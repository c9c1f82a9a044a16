# DDS Security end to end (issue 20): a PKI made by `rockex security init`
# for the test's leased domain; real processes, Cyclone's real plugins.
rockex_executable(NAME security_peer SOURCES security_peer.cc DEPS rockex_dds rockex_util rockex_idl)
set_target_properties(security_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

rockex_test(NAME security_system_test SOURCES security_system_test.cc
  DEPS rockex_test_support rockex_recording rockex_dds rockex_idl rockex_rig nlohmann_json::nlohmann_json
  LABELS system TIMEOUT 300)
add_dependencies(security_system_test security_peer rockex rockex-arm_driver rockex-rig_sim rockex-mocap_bridge
  rockex-estimator rockex-optimizer rockex-model_server rockex-recorder)

# The same across network namespaces (root; exit 77 skips otherwise): the
# deploy/netns runner with a PKI, an intruder node on the bridge (plain,
# another rig's identity, the operator) and a secure campaign trial. About 50 s.
add_test(NAME netns_security_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_security_test.sh
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(netns_security_test PROPERTIES LABELS "system;deploy" TIMEOUT 300 SKIP_RETURN_CODE 77
  ENVIRONMENT "ROCKEX_BIN=${CMAKE_BINARY_DIR}/bin;ROCKEX_SOURCE=${CMAKE_SOURCE_DIR};ROCKEX_TEST_TMP=${CMAKE_BINARY_DIR}/tests/deploy;ROCKEX_SECURITY_PEER=$<TARGET_FILE:security_peer>")
