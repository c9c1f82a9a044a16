# Deployment (deploy/docker, deploy/netns): shell-script tests, registered
# with add_test directly (rockex_test is for GoogleTest binaries) and given
# the same environment (ROCKEX_BIN, ROCKEX_SOURCE). Exit code 77 is a skip:
# docker-compose not installed, or not root / no `ip netns`.
set(_deploy_env "ROCKEX_BIN=${CMAKE_BINARY_DIR}/bin;ROCKEX_SOURCE=${CMAKE_SOURCE_DIR};ROCKEX_TEST_TMP=${CMAKE_BINARY_DIR}/tests/deploy")

# Static: docker-compose config (both variants), Cyclone accepts the XML,
# Dockerfile package lists against ldd and deploy/setup.sh. About 10 s.
add_test(NAME deploy_compose_config_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compose_config_test.sh
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_compose_config_test PROPERTIES
  LABELS "integration;deploy" TIMEOUT 120 SKIP_RETURN_CODE 77 ENVIRONMENT "${_deploy_env}")

# For real on network namespaces (root): one model server, two rigs' campaigns
# concurrently, partition isolation, unicast discovery, teardown on SIGINT,
# cleanup of stale runs. About 90 s (a minute more on the first run, which
# trains the model it caches in build/tests/deploy).
add_test(NAME deploy_netns_system_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_system_test.sh
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_netns_system_test PROPERTIES
  LABELS "system;deploy" TIMEOUT 400 SKIP_RETURN_CODE 77 ENVIRONMENT "${_deploy_env}")

# Failover (root, network namespaces): two model-server replicas, SIGKILL of
# the one in use mid-campaign; clients on the survivor within 3 s, no step
# moves on a stale estimate or a missing prediction, verdicts, the restarted
# replica ready again. About 75 s.
add_test(NAME deploy_netns_failover_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_failover_test.sh
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_netns_failover_test PROPERTIES
  LABELS "system;deploy" TIMEOUT 400 SKIP_RETURN_CODE 77 ENVIRONMENT "${_deploy_env}")

# Faults (root, network namespaces): SIGKILL and restart of the estimator, the
# optimizer and the mocap bridge during trials; the arm at rest within one
# step, the rig runs its next trials with verdicts, the recorder loses
# nothing. About 70 s.
add_test(NAME deploy_netns_fault_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_fault_test.sh
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_netns_fault_test PROPERTIES
  LABELS "system;deploy" TIMEOUT 400 SKIP_RETURN_CODE 77 ENVIRONMENT "${_deploy_env}")
