# The rockex CLI: main.cc plus every cmd_*.cc (each registers a subcommand).
#
# rockex_cli_core: the CLI's logic without a network, unit-tested in
# tests/unit/cli: what `collect` commands, datasets from recordings (it
# decodes CDR but opens no participant), the Fig. 6 statistics.
if(TARGET rockex_recording AND TARGET rockex_dds AND TARGET rockex_rig AND TARGET rockex_estimator_core)
  rockex_library(NAME rockex_cli_core SOURCES collect_plan.cc dataset_extract.cc lambda_study.cc
    DEPS rockex_recording rockex_dds rockex_rig rockex_idl_text rockex_idl rockex_estimator_core)
  target_include_directories(rockex_cli_core PUBLIC ${CMAKE_SOURCE_DIR}/services)
endif()
# rockex_cli_rig: a rig as child processes (RigStack), driven over DDS
# (RigSession), the binaries' paths; tested in tests/integration/cli.
set(_rig_sources rig_stack.cc self_path.cc run_self.cc)
set(_rig_deps rockex_util)
if(TARGET rockex_dds)
  list(APPEND _rig_sources rig_session.cc)
  list(APPEND _rig_deps rockex_dds rockex_idl)
endif()
rockex_library(NAME rockex_cli_rig SOURCES ${_rig_sources} DEPS ${_rig_deps})
target_include_directories(rockex_cli_rig PUBLIC ${CMAKE_SOURCE_DIR}/services)
# A command file may declare the libraries it needs with a line
#   // rockex-cli-requires: rockex_sim rockex_gp
# and is left out when one of them is not part of this build (ROCKEX_PACKAGES).
file(GLOB _all_cmds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
set(_cmds)
foreach(_cmd ${_all_cmds})
  file(STRINGS ${_cmd} _req REGEX "^// rockex-cli-requires:" LIMIT_COUNT 1)
  set(_ok TRUE)
  if(_req)
    string(REGEX REPLACE "^// rockex-cli-requires:[ ]*" "" _req "${_req}")
    string(REPLACE " " ";" _req "${_req}")
    foreach(_t ${_req})
      if(NOT TARGET ${_t})
        set(_ok FALSE)
      endif()
    endforeach()
  endif()
  if(_ok)
    list(APPEND _cmds ${_cmd})
  endif()
endforeach()
set(_libs rockex_util rockex_cli_rig)
foreach(_lib rockex_dds rockex_dds_echo rockex_gp rockex_rig rockex_ukf rockex_control rockex_natnet
             rockex_recording rockex_sim rockex_proto rockex_model_client rockex_idl_text rockex_campaign
             rockex_pipeline rockex_cli_core rockex_estimator_offline rockex_estimator_options)
  if(TARGET ${_lib})
    list(APPEND _libs ${_lib})
  endif()
endforeach()
set(_engine)
if(TARGET rockex_dds AND TARGET rockex_campaign)
  list(APPEND _engine campaign_runner.cc)  # the campaign engine of `campaign`, `reproduce` and `learn`
endif()
rockex_executable(NAME rockex SOURCES main.cc plot_script.cc ${_engine} ${_cmds} DEPS ${_libs})
target_compile_definitions(rockex PRIVATE ROCKEX_VERSION="${PROJECT_VERSION}")
target_include_directories(rockex PRIVATE ${CMAKE_SOURCE_DIR}/services)
