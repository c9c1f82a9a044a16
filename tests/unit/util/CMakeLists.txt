# Unit tests of the shared command-line conventions (rockex_util).
rockex_test(NAME util_cli_test SOURCES cli_test.cc DEPS rockex_util)
