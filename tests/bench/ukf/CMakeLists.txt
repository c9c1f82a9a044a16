rockex_bench(NAME ukf_bench SOURCES ukf_bench.cc DEPS rockex_ukf)
