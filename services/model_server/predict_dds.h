// The model server's DDS glue: PredictRequest -> PredictQuery and
// PredictAnswer -> PredictReply (predict_service.h holds the logic).
#pragma once

#include "dds/types.h"
#include "model_server/predict_service.h"

namespace rockex::model_server {

// A view of the request's inputs: valid while `request` lives.
PredictQuery QueryOf(const rockex_PredictRequest& request);

// Fills every field of the reply but its rpc header (client_id, seq,
// server_id: the rpc server's): status, error (truncated to its bound),
// n_points, model id and version, and on RPC_OK mean and variance (and the
// gradients when the answer has them) as row-major sequences allocated with
// dds_alloc (released with the sample).
void ToDds(const PredictAnswer& answer, rockex_PredictReply& reply);

}  // namespace rockex::model_server
