# The model server's client side: BatchPredictor over DDS rpc.
rockex_library(NAME rockex_model_client SOURCES remote_predictor.cc DEPS rockex_dds Eigen3::Eigen)
