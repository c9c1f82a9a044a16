# rockex_rig: the rig's quantities (features), its messages as plain types
# (messages.h; their DDS converters are in common/dds) and the dataset CSV. No DDS.
rockex_library(NAME rockex_rig
  SOURCES dataset.cc episode_tracker.cc features.cc messages.cc
  DEPS Eigen3::Eigen rockex_util)
