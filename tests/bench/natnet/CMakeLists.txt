# NatNet parser / bridge core / UDP loopback throughput (Google Benchmark).
rockex_bench(NAME natnet_bench SOURCES natnet_bench.cc DEPS rockex_natnet rockex_mocap_core)
