# rockex_control: capture cost (eq. 21-22), batched optimizer, GP rollout and look-ahead, Fig. 3 stage machine, baseline (pure maths, no I/O).
rockex_library(NAME rockex_control
  SOURCES cost.cc optimizer.cc gp_rollout.cc lookahead.cc optimal_map.cc stage_machine.cc model_engage.cc scripted_baseline.cc
  DEPS rockex_ukf rockex_rig Eigen3::Eigen NLopt::nlopt)
