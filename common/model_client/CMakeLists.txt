# The model server's client side: BatchPredictor over DDS rpc, and which
# model's domain applies (DDS-free, so the services' cores can use it).
rockex_library(NAME rockex_model_domain SOURCES model_domain.cc DEPS rockex_control)
rockex_library(NAME rockex_model_client SOURCES remote_predictor.cc model_status.cc
  DEPS rockex_model_domain rockex_dds Eigen3::Eigen)
