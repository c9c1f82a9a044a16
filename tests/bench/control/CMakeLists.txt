rockex_bench(NAME control_bench SOURCES control_bench.cc DEPS rockex_control)
