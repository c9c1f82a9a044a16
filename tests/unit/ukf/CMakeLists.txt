rockex_test(NAME ukf_sigma_points_test SOURCES sigma_points_test.cc DEPS rockex_ukf)
rockex_test(NAME ukf_ukf_test SOURCES ukf_test.cc DEPS rockex_ukf)
rockex_test(NAME ukf_gp_ukf_test SOURCES gp_ukf_test.cc DEPS rockex_ukf)
rockex_test(NAME ukf_consistency_test SOURCES consistency_test.cc DEPS rockex_ukf)
