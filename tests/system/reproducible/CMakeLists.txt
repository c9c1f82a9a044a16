# Same seed, same results: collect, lambda-study and capture campaigns run
# twice, the second time with both cores kept busy; and a service killed
# mid-campaign is an aborted trial, restarted, not a controller failure; a
# recorded trial replayed through a fresh estimator gives the same estimates.
rockex_test(NAME reproducible_system_test SOURCES reproducible_test.cc
  DEPS rockex_test_support rockex_recording rockex_dds rockex_idl nlohmann_json::nlohmann_json LABELS system TIMEOUT 1500)
add_dependencies(reproducible_system_test rockex rockex-rig_sim rockex-arm_driver rockex-mocap_bridge
  rockex-estimator rockex-optimizer rockex-model_server rockex-recorder)
