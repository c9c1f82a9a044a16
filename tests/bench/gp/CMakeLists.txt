# GP benchmarks (Google Benchmark); sklearn_baseline.py is the external baseline.
rockex_bench(NAME gp_bench SOURCES gp_bench.cc DEPS rockex_gp rockex_rig)
