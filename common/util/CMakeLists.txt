rockex_library(NAME rockex_util
  SOURCES cli.cc csv.cc logging.cc process.cc quote.cc suggest.cc
  DEPS CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
