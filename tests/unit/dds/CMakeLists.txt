rockex_test(NAME dds_raw_test SOURCES raw_test.cc DEPS rockex_dds)
