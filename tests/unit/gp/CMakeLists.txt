# Unit tests of rockex_gp: one binary per unit.
foreach(_unit kernel cholesky triangular variance_calibration marginal_likelihood rock_motion_model training model_file metrics
              collapsed_bound sparse_gaussian_process inducing_inputs sparse_training)
  rockex_test(NAME gp_${_unit}_test SOURCES ${_unit}_test.cc DEPS rockex_gp TIMEOUT 120)
endforeach()
