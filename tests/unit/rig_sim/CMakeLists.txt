# Unit tests of the rig simulator's logic (rockex_rig_sim_core): no network.
rockex_test(NAME rig_sim_mocap_stream_test SOURCES mocap_stream_test.cc DEPS rockex_rig_sim_core)
rockex_test(NAME rig_sim_core_test SOURCES rig_core_test.cc DEPS rockex_rig_sim_core)
