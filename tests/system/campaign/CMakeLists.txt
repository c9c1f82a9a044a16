# The closed loop end to end: collect -> dataset -> train, then a 3-trial GP
# campaign with every service a process on real DDS (label system).
rockex_test(NAME campaign_system_test SOURCES campaign_system_test.cc
  DEPS rockex_test_support nlohmann_json::nlohmann_json LABELS system TIMEOUT 900)
add_dependencies(campaign_system_test rockex rockex-rig_sim rockex-arm_driver rockex-mocap_bridge rockex-estimator
  rockex-optimizer rockex-model_server rockex-recorder)
