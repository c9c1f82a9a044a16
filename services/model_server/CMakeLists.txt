# model_server: the GP rock-motion model over DDS request/reply.
rockex_library(NAME rockex_model_server_core SOURCES predict_service.cc DEPS rockex_gp rockex_dds)
target_include_directories(rockex_model_server_core PUBLIC ${CMAKE_SOURCE_DIR}/services)
rockex_executable(NAME rockex-model_server SOURCES main.cc DEPS rockex_model_server_core rockex_util)
