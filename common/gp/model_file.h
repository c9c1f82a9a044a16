// The model artifact: save a RockMotionModel with its provenance to a
// Protocol Buffers file (idl/model_file.proto) and load it back. Loading
// re-factorises the covariances and checks everything; it never trusts the
// file.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "gp/predictor.h"
#include "gp/rock_motion_model.h"

namespace rockex::gp {

// Format 1 holds an exact model; format 2 either kind; format 3 either kind
// with a prior mean function (idl/model_file.proto). Each model is written
// with the lowest version that holds it, so older readers read what they
// can and refuse what they would misread; all three are read.
inline constexpr std::uint32_t kModelFormatVersion = 1;
inline constexpr std::uint32_t kSparseModelFormatVersion = 2;
inline constexpr std::uint32_t kMeanFunctionModelFormatVersion = 3;

// Any reason a model file cannot be written or used: unreadable, truncated,
// corrupt (checksum), wrong magic or version, inconsistent sizes, non-finite
// or invalid numbers, a covariance that does not factorise.
class ModelFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ModelProvenance {
  std::string dataset_hash;                   // e.g. rig::Dataset::content_hash
  std::int64_t created_unix_s = 0;
  std::string tool_version;
  // Per output, the fit's objective at its optimum (nats): the NLL for an
  // exact model, -F (the negative collapsed bound) for a sparse one.
  std::array<double, kOutputDim> nll{};
};

struct LoadedModel {
  std::unique_ptr<RockMotionModel> model;     // never null; model->kind() says which kind
  ModelProvenance provenance;
  Eigen::VectorXd input_min, input_max;       // 8 each, training range
  std::uint32_t format_version = 0;
  std::string file_hash;                      // "fnv1a64:<hex>" of the file bytes: a model id
};

// The file bytes for `model`.
std::string SerializeModel(const RockMotionModel& model, const ModelProvenance& provenance);
// Writes SerializeModel to `path` (via a temporary file and rename, so a
// reader never sees half a file). Throws ModelFileError on I/O failure.
void SaveModelFile(const std::string& path, const RockMotionModel& model, const ModelProvenance& provenance);

// Parses and checks file bytes; throws ModelFileError saying why not.
LoadedModel ParseModel(std::string_view bytes);
// Reads `path` and ParseModel; throws ModelFileError (message names the path).
LoadedModel LoadModelFile(const std::string& path);

}  // namespace rockex::gp
