# Benchmarks of rockex_sim (run by hand: build-sim/bench/sim_bench).
rockex_bench(NAME sim_bench SOURCES sim_bench.cc DEPS rockex_sim)
