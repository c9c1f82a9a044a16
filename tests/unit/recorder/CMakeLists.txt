# Unit tests of the recorder and the training-data pipeline (rockex_pipeline).
rockex_test(NAME recorder_bounded_queue_test SOURCES bounded_queue_test.cc DEPS rockex_pipeline)
rockex_test(NAME recorder_core_test SOURCES recorder_core_test.cc DEPS rockex_pipeline)
rockex_test(NAME recorder_dataset_extract_test SOURCES dataset_extract_test.cc DEPS rockex_pipeline)
rockex_test(NAME recorder_collect_plan_test SOURCES collect_plan_test.cc DEPS rockex_pipeline)
