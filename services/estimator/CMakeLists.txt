# estimator: RockPose + BucketState + BucketCommand -> GP-UKF -> RockEstimate.
# rockex_estimator_core is the DDS-free logic (unit-tested in tests/unit/estimator,
# also run offline by `rockex estimate`), on the plain messages of common/rig
# (their DDS converters: common/dds/rig_convert.h); rockex_estimator_offline
# feeds it recorded CDR bytes (dds::DecodeCdr).
rockex_library(NAME rockex_estimator_core SOURCES pose_selector.cc estimator_core.cc
  DEPS rockex_ukf rockex_rig Eigen3::Eigen)
target_include_directories(rockex_estimator_core PUBLIC ${CMAKE_SOURCE_DIR}/services)

# The filter's command-line options, shared by the service and the CLI's offline runs.
rockex_library(NAME rockex_estimator_options SOURCES filter_options.cc DEPS rockex_estimator_core rockex_gp rockex_util)

if(TARGET rockex_recording)
  rockex_library(NAME rockex_estimator_offline SOURCES offline.cc DEPS rockex_estimator_core rockex_dds rockex_recording)
endif()

if(TARGET rockex_model_client AND TARGET rockex_gp)
  rockex_executable(NAME rockex-estimator SOURCES main.cc
    DEPS rockex_estimator_core rockex_estimator_options rockex_model_client rockex_gp rockex_dds rockex_util spdlog::spdlog)
endif()
