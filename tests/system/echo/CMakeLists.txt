# `rockex echo` with no QoS flags against a running small-pit rig: a sample
# from every topic a collect run (and a model server) writes; and the
# one-line reason when a writer's QoS does not match.
rockex_test(NAME echo_system_test SOURCES echo_system_test.cc
  DEPS rockex_test_support rockex_dds rockex_idl rockex_rig LABELS system TIMEOUT 180)
add_dependencies(echo_system_test rockex rockex-rig_sim rockex-arm_driver rockex-mocap_bridge rockex-recorder
  rockex-model_server)
