# Unit tests of rockex_rig.
rockex_test(NAME rig_dataset_test SOURCES dataset_test.cc DEPS rockex_rig)
rockex_test(NAME rig_features_test SOURCES features_test.cc DEPS rockex_rig)
rockex_test(NAME rig_angle_test SOURCES angle_test.cc DEPS rockex_rig rockex_ukf)
rockex_test(NAME rig_episode_tracker_test SOURCES episode_tracker_test.cc DEPS rockex_rig)
