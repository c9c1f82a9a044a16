# recorder: every topic of a rig into MCAP files; and the training-data
# pipeline logic used by `rockex collect|dataset|replay`. rockex_pipeline is
# the DDS-network-free logic (it decodes CDR with rockex_dds but opens no
# participant), unit-tested in tests/unit/recorder.
rockex_library(NAME rockex_pipeline
  SOURCES recorder_core.cc rig_topics.cc dataset_extract.cc collect_plan.cc
  DEPS rockex_recording rockex_rig_schema rockex_dds rockex_rig rockex_idl_text rockex_idl)

rockex_executable(NAME rockex-recorder SOURCES main.cc
  DEPS rockex_pipeline rockex_scene rockex_dds rockex_util rockex_idl CycloneDDS::ddsc spdlog::spdlog Threads::Threads)
