# rockex_gp: the Gaussian-process rock-motion model (kernel, likelihood,
# fitting, batched prediction) and its model file.
rockex_library(NAME rockex_gp
  SOURCES kernel.cc cholesky.cc triangular.cc marginal_likelihood.cc gaussian_process.cc training.cc
          sparse_gaussian_process.cc collapsed_bound.cc inducing_inputs.cc sparse_training.cc
          mean_function.cc rock_motion_model.cc model_file.cc metrics.cc
  DEPS Eigen3::Eigen NLopt::nlopt rockex_proto rockex_util)
