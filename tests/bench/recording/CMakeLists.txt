# MCAP writer/recovery/reader throughput (Google Benchmark, run by hand).
rockex_bench(NAME recording_mcap_bench SOURCES mcap_writer_bench.cc DEPS rockex_recording)
