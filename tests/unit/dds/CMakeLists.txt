rockex_test(NAME dds_raw_test SOURCES raw_test.cc DEPS rockex_dds rockex_test_support)
rockex_test(NAME dds_rpc_workers_test SOURCES rpc_workers_test.cc DEPS rockex_dds rockex_test_support)
rockex_test(NAME dds_catalog_qos_test SOURCES catalog_qos_test.cc DEPS rockex_dds rockex_test_support)
