# optimizer: RockEstimate + BucketState -> capture controller (Fig. 3) -> BucketCommand, ControllerState.
# rockex_optimizer_core is the DDS-free logic, unit-tested in tests/unit/optimizer.
rockex_library(NAME rockex_optimizer_core SOURCES optimizer_core.cc
  DEPS rockex_control rockex_rig)
target_include_directories(rockex_optimizer_core PUBLIC ${CMAKE_SOURCE_DIR}/services)

if(TARGET rockex_model_client)
  rockex_executable(NAME rockex-optimizer SOURCES main.cc
    DEPS rockex_optimizer_core rockex_model_client rockex_model_domain rockex_gp rockex_dds rockex_util spdlog::spdlog)
endif()
