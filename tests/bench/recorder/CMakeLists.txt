# The recorder's sustained throughput through DDS from a publisher (zero drops).
rockex_bench(NAME recorder_bench SOURCES recorder_bench.cc
  DEPS rockex_test_support rockex_dds rockex_idl CycloneDDS::ddsc)
add_dependencies(recorder_bench rockex-recorder)
