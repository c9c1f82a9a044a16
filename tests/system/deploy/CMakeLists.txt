# Deployment (deploy/docker, deploy/netns): shell-script tests, registered
# with add_test directly (rockex_test is for GoogleTest binaries) and given
# the same environment (ROCKEX_BIN, ROCKEX_SOURCE). Exit code 77 is a skip:
# docker-compose not installed, or not root / no `ip netns`.
set(_deploy_env "ROCKEX_BIN=${CMAKE_BINARY_DIR}/bin;ROCKEX_SOURCE=${CMAKE_SOURCE_DIR};ROCKEX_TEST_TMP=${CMAKE_BINARY_DIR}/tests/deploy")

# rockex_deploy_test(NAME SCRIPT LABELS TIMEOUT): one shell-script test.
function(rockex_deploy_test name script labels timeout)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES
    LABELS "${labels}" TIMEOUT ${timeout} SKIP_RETURN_CODE 77 ENVIRONMENT "${_deploy_env}")
endfunction()

# Static: docker-compose config (both variants), Cyclone accepts the XML,
# Dockerfile package lists against ldd and deploy/setup.sh. About 10 s.
rockex_deploy_test(deploy_compose_config_test compose_config_test.sh "integration;deploy" 120)

# For real on network namespaces (root): one model server, two rigs' campaigns
# concurrently, partition isolation, unicast discovery, teardown on SIGINT,
# cleanup of stale runs. About 90 s (a minute more on the first run, which
# trains the model it caches in build/tests/deploy).
rockex_deploy_test(deploy_netns_system_test netns_system_test.sh "system;deploy" 400)

# Failover (root, network namespaces): two model-server replicas, SIGKILL of
# the one in use mid-campaign; clients on the survivor within 3 s, no step
# moves on a stale estimate or a missing prediction, verdicts, the restarted
# replica ready again. About 75 s.
rockex_deploy_test(deploy_netns_failover_test netns_failover_test.sh "system;deploy" 400)

# Faults (root, network namespaces): SIGKILL and restart of the estimator, the
# optimizer and the mocap bridge during trials; the arm at rest within one
# step, the rig runs its next trials with verdicts, the recorder loses
# nothing. About 70 s.
rockex_deploy_test(deploy_netns_fault_test netns_fault_test.sh "system;deploy" 400)

# For real in containers (deploy/docker): the engine (docker, else podman set
# up by deploy/docker/local-engine.sh on the first run, about 80 s more), the
# runtime image assembled from this build's binaries, compute + rig1 + rig2
# with docker-compose, health checks, a 2-trial campaign per rig through the
# containers, the model server killed mid-trial and brought back by
# `restart:` (each rig's steps answered by the new server, one more trial on
# a rig whose campaign ended before it was back), the recordings on the
# volumes, teardown. About 100 s. Alone: ctest -L compose.
rockex_deploy_test(deploy_compose_system_test compose_system_test.sh "system;compose" 600)
# One of the longest tests: started first under ctest -j on a fresh build
# (no cost data to order by yet), so it does not lengthen the run's tail.
set_tests_properties(deploy_compose_system_test PROPERTIES COST 200)
