# rockex_rig: the rig's quantities (features) and the dataset CSV. No DDS.
rockex_library(NAME rockex_rig
  SOURCES dataset.cc features.cc
  DEPS Eigen3::Eigen rockex_util)
