# Unit tests of the shared command-line conventions and helpers (rockex_util).
rockex_test(NAME util_cli_test SOURCES cli_test.cc DEPS rockex_util)
rockex_test(NAME util_quote_test SOURCES quote_test.cc DEPS rockex_util)
rockex_test(NAME util_suggest_test SOURCES suggest_test.cc DEPS rockex_util)
rockex_test(NAME util_csv_test SOURCES csv_test.cc DEPS rockex_util)
rockex_test(NAME util_process_test SOURCES process_test.cc DEPS rockex_util)
