# Unit tests of rockex_gp: one binary per unit.
foreach(_unit kernel cholesky triangular variance_calibration marginal_likelihood rock_motion_model training model_file metrics)
  rockex_test(NAME gp_${_unit}_test SOURCES ${_unit}_test.cc DEPS rockex_gp TIMEOUT 120)
endforeach()
