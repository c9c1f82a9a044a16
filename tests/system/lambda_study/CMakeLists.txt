# `rockex lambda-study` end to end on the simulated rig (collect child with
# the whole rig stack, offline estimator, CSVs, summary and plot), small.
if(TARGET rockex AND TARGET rockex-rig_sim AND TARGET rockex-arm_driver AND TARGET rockex-mocap_bridge
   AND TARGET rockex-recorder AND TARGET rockex_gp)
  rockex_test(NAME lambda_study_system_test SOURCES lambda_study_system_test.cc
    DEPS rockex_test_support rockex_gp LABELS system TIMEOUT 180)
  add_dependencies(lambda_study_system_test rockex rockex-rig_sim rockex-arm_driver rockex-mocap_bridge rockex-recorder)
endif()
