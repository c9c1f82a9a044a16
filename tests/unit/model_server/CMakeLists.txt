# Unit tests of the model server's request handling and its DDS conversion.
rockex_test(NAME model_server_predict_test SOURCES predict_service_test.cc DEPS rockex_model_server_dds)
