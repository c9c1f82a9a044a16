# model_server: the GP rock-motion model over DDS request/reply.
# rockex_model_server_core is the logic on plain types (predict_service.h;
# it names the IDL's status codes, and opens nothing); rockex_model_server_dds
# the request/reply conversion (predict_dds.h). Both unit-tested in
# tests/unit/model_server.
rockex_library(NAME rockex_model_server_core SOURCES predict_service.cc DEPS rockex_gp rockex_idl)
target_include_directories(rockex_model_server_core PUBLIC ${CMAKE_SOURCE_DIR}/services)
rockex_library(NAME rockex_model_server_dds SOURCES predict_dds.cc DEPS rockex_model_server_core rockex_dds)
rockex_executable(NAME rockex-model_server SOURCES main.cc DEPS rockex_model_server_dds rockex_util)
