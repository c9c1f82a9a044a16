# recorder: every topic of a rig into MCAP files. rockex_pipeline is its
# DDS-network-free logic (the recorder core and the rig's topic list, also
# used by `rockex replay`; it decodes CDR with rockex_dds but opens no
# participant), unit-tested in tests/unit/recorder.
rockex_library(NAME rockex_pipeline
  SOURCES recorder_core.cc rig_topics.cc
  DEPS rockex_recording rockex_rig_schema rockex_dds rockex_rig rockex_idl_text rockex_idl)

rockex_executable(NAME rockex-recorder SOURCES main.cc
  DEPS rockex_pipeline rockex_scene rockex_dds rockex_util rockex_idl CycloneDDS::ddsc spdlog::spdlog Threads::Threads)
