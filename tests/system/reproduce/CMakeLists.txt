# `rockex reproduce table2` end to end on the small pit: a tiny collection,
# training, two variants on one condition with two rigs at once, the table
# and its figure; a rerun resumes (no campaign run again).
rockex_test(NAME reproduce_system_test SOURCES reproduce_test.cc
  DEPS rockex_test_support nlohmann_json::nlohmann_json LABELS system TIMEOUT 1200)
add_dependencies(reproduce_system_test rockex rockex-rig_sim rockex-arm_driver rockex-mocap_bridge
  rockex-estimator rockex-optimizer rockex-model_server rockex-recorder)
# `rockex learn`: one round adds its ENGAGE steps, refits and hot-swaps the
# model into the running server; the next trial predicts with it.
rockex_test(NAME learn_system_test SOURCES learn_test.cc
  DEPS rockex_test_support LABELS system TIMEOUT 1200)
add_dependencies(learn_system_test rockex rockex-rig_sim rockex-arm_driver rockex-mocap_bridge
  rockex-estimator rockex-optimizer rockex-model_server rockex-recorder)
