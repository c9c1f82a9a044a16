# The rockex CLI: main.cc plus every cmd_*.cc (each registers a subcommand).
file(GLOB _cmds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
set(_libs rockex_util)
foreach(_lib rockex_dds rockex_rpc rockex_gp rockex_rig rockex_ukf rockex_control rockex_natnet
             rockex_recording rockex_sim rockex_proto rockex_model_client rockex_services)
  if(TARGET ${_lib})
    list(APPEND _libs ${_lib})
  endif()
endforeach()
rockex_executable(NAME rockex SOURCES main.cc ${_cmds} DEPS ${_libs})
target_compile_definitions(rockex PRIVATE ROCKEX_VERSION="${PROJECT_VERSION}")
target_include_directories(rockex PRIVATE ${CMAKE_SOURCE_DIR}/services)
