# rockex_ukf: generic UKF and the GP-UKF rock estimator (pure maths, no I/O).
rockex_library(NAME rockex_ukf
  SOURCES status.cc angles.cc sigma_points.cc ukf.cc linear_measurement_model.cc gp_transition.cc rock_measurement_model.cc gp_ukf.cc
    consistency.cc noise_scale_tuning.cc
  DEPS Eigen3::Eigen)
