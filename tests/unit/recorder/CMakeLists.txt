# Unit tests of the recorder (rockex_pipeline).
rockex_test(NAME recorder_bounded_queue_test SOURCES bounded_queue_test.cc DEPS rockex_pipeline)
rockex_test(NAME recorder_core_test SOURCES recorder_core_test.cc DEPS rockex_pipeline)
