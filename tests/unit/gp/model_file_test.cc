// Model file: round trip gives identical predictions, for both kinds; a
// format 1 file written before the sparse kind loads as exact and saves
// back byte for byte; truncated, corrupt, wrong-version, inconsistent and
// missing files are ModelFileError, never a crash.
#include "gp/model_file.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gp/fnv1a.h"
#include "gp/inducing_inputs.h"
#include "model_file.pb.h"
#include "unit/gp/synthetic_data.h"

namespace rockex::gp {
namespace {

std::unique_ptr<RockMotionModel> MakeModel() {
  const auto data = testing::MakeSyntheticData(50);
  OutputHyperparameters hs;
  for (int j = 0; j < 3; ++j) {
    hs[j].signal_variance = 1e-4 * (j + 1);
    hs[j].noise_variance = 1e-6 * (j + 1);
    hs[j].prior_mean = 0.001 * j;
    hs[j].length_scales = Eigen::VectorXd::Constant(8, 0.5);
    hs[j].length_scales[0] = 0.07;
  }
  std::string error;
  return RockMotionModel::Create(data.inputs, data.outputs, hs, &error);
}

std::unique_ptr<RockMotionModel> MakeSparseModel() {
  const auto data = testing::MakeSyntheticData(50);
  const std::unique_ptr<RockMotionModel> exact = MakeModel();
  OutputHyperparameters hs;
  OutputInducingInputs z;
  for (int j = 0; j < 3; ++j) {
    hs[j] = exact->hyperparameters(j);
    z[j] = ChooseInducingInputs(data.inputs, 6 + j, 3);
  }
  std::string error;
  return RockMotionModel::CreateSparse(data.inputs, data.outputs, hs, z, &error);
}

ModelProvenance Provenance() {
  ModelProvenance p;
  p.dataset_hash = "fnv1a64:0123456789abcdef";
  p.created_unix_s = 1700000000;
  p.tool_version = "0.1.0";
  p.nll = {-100.5, -200.25, -50.0};
  return p;
}

void ExpectError(const std::string& bytes, const std::string& what_part) {
  try {
    ParseModel(bytes);
    ADD_FAILURE() << "no error for: " << what_part;
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find(what_part), std::string::npos) << e.what();
  }
}

// A serialised model opened up: its body can be edited and sealed again
// with a valid checksum, so that the loader's body checks are reached.
struct Sealed {
  rockex::model::ModelFile file;
  rockex::model::ModelBody body;
  explicit Sealed(const std::string& bytes) {
    EXPECT_TRUE(file.ParseFromString(bytes));
    EXPECT_TRUE(body.ParseFromString(file.body()));
  }
  std::string Reseal(const rockex::model::ModelBody& b) const {
    rockex::model::ModelFile f = file;
    f.set_body(b.SerializeAsString());
    f.set_body_fnv1a64(Fnv1a64(f.body()));
    return f.SerializeAsString();
  }
};

TEST(ModelFileTest, RoundTripGivesIdenticalPredictions) {
  const auto model = MakeModel();
  ASSERT_TRUE(model);
  const auto path = (std::filesystem::temp_directory_path() / "rockex_model_file_test.pb").string();
  SaveModelFile(path, *model, Provenance());
  const LoadedModel loaded = LoadModelFile(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(loaded.model);
  EXPECT_EQ(loaded.format_version, kModelFormatVersion);
  EXPECT_EQ(loaded.provenance.dataset_hash, "fnv1a64:0123456789abcdef");
  EXPECT_EQ(loaded.provenance.created_unix_s, 1700000000);
  EXPECT_EQ(loaded.provenance.tool_version, "0.1.0");
  EXPECT_EQ(loaded.provenance.nll[1], -200.25);
  EXPECT_EQ(loaded.input_min, model->input_min());
  EXPECT_EQ(loaded.input_max, model->input_max());
  EXPECT_EQ(loaded.file_hash.rfind("fnv1a64:", 0), 0u);
  const auto query = testing::MakeSyntheticData(9, 42);
  BatchPrediction a, b;
  ASSERT_TRUE(model->Predict(query.inputs, true, a).ok);
  ASSERT_TRUE(loaded.model->Predict(query.inputs, true, b).ok);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.variance, b.variance);
  EXPECT_EQ(a.mean_gradient, b.mean_gradient);
  EXPECT_EQ(a.variance_gradient, b.variance_gradient);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(loaded.model->hyperparameters(j).length_scales, model->hyperparameters(j).length_scales);
    EXPECT_EQ(loaded.model->hyperparameters(j).noise_variance, model->hyperparameters(j).noise_variance);
  }
}

TEST(ModelFileTest, SparseRoundTripGivesIdenticalPredictions) {
  const auto model = MakeSparseModel();
  ASSERT_TRUE(model);
  const LoadedModel loaded = ParseModel(SerializeModel(*model, Provenance()));
  EXPECT_EQ(loaded.format_version, kSparseModelFormatVersion);
  ASSERT_EQ(loaded.model->kind(), ModelKind::kSparseVariational);
  EXPECT_EQ(loaded.model->training_size(), 50);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(loaded.model->sparse_output_gp(j).inducing_inputs(), model->sparse_output_gp(j).inducing_inputs());
    EXPECT_EQ(loaded.model->sparse_output_gp(j).bound(), model->sparse_output_gp(j).bound());
  }
  const auto query = testing::MakeSyntheticData(9, 42);
  BatchPrediction a, b;
  ASSERT_TRUE(model->Predict(query.inputs, true, a).ok);
  ASSERT_TRUE(loaded.model->Predict(query.inputs, true, b).ok);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.variance, b.variance);
  EXPECT_EQ(a.mean_gradient, b.mean_gradient);
  EXPECT_EQ(a.variance_gradient, b.variance_gradient);
}

// tests/unit/gp/data/demo_format1.pb: models/demo.pb as main wrote it
// before the sparse kind existed (format 1, no kind field).
TEST(ModelFileTest, AFormatOneFileLoadsAsExactAndSavesBackByteForByte) {
  const char* source = std::getenv("ROCKEX_SOURCE");
  ASSERT_NE(source, nullptr) << "ROCKEX_SOURCE is set by ctest";
  const std::string path = std::string(source) + "/tests/unit/gp/data/demo_format1.pb";
  const LoadedModel loaded = LoadModelFile(path);
  EXPECT_EQ(loaded.format_version, 1u);
  EXPECT_EQ(loaded.model->kind(), ModelKind::kExact);
  EXPECT_GT(loaded.model->training_size(), 0);
  std::ifstream f(path, std::ios::binary);
  std::ostringstream original;
  original << f.rdbuf();
  EXPECT_EQ(SerializeModel(*loaded.model, loaded.provenance), original.str());
}

TEST(ModelFileTest, InconsistentSparseBodyIsAnError) {
  const Sealed sealed(SerializeModel(*MakeSparseModel(), Provenance()));
  const rockex::model::ModelBody& body = sealed.body;
  auto reseal = [&](const rockex::model::ModelBody& b) { return sealed.Reseal(b); };
  rockex::model::ModelBody b = body;
  b.mutable_outputs(1)->set_inducing_size(8);
  ExpectError(reseal(b), "inducing inputs have the wrong size");
  b = body;
  b.mutable_outputs(0)->set_inducing_inputs(5, std::nan(""));
  ExpectError(reseal(b), "inducing inputs are not finite");
  b = body;
  b.mutable_outputs(2)->set_inducing_size(0);
  b.mutable_outputs(2)->clear_inducing_inputs();
  ExpectError(reseal(b), "no inducing inputs");
  b = body;
  b.mutable_outputs(1)->set_inducing_size(51);
  for (int k = 0; k < (51 - 7) * 8; ++k) b.mutable_outputs(1)->add_inducing_inputs(0.01 * k);
  ExpectError(reseal(b), "51 inducing inputs, more than its 50 training rows");
  b = body;
  b.mutable_outputs(2)->add_calibration_scores(1.0);
  ExpectError(reseal(b), "no variance calibration");
  b = body;
  b.set_kind(static_cast<rockex::model::ModelKind>(7));
  ExpectError(reseal(b), "kind 7 is not supported");
  b = body;
  b.set_kind(rockex::model::MODEL_KIND_EXACT);
  ExpectError(reseal(b), "is exact but has inducing inputs");
  // A format 1 envelope around a sparse body: older writers never made one.
  rockex::model::ModelFile f;
  ASSERT_TRUE(f.ParseFromString(reseal(body)));
  f.set_format_version(1);
  ExpectError(f.SerializeAsString(), "format 1 is exact only");
}

TEST(ModelFileTest, TruncatedFileIsAnError) {
  const std::string bytes = SerializeModel(*MakeModel(), Provenance());
  for (std::size_t len : {std::size_t{0}, std::size_t{1}, std::size_t{10}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_THROW(ParseModel(bytes.substr(0, len)), ModelFileError) << "length " << len;
  }
}

TEST(ModelFileTest, FlippedBytesAreAnError) {
  const std::string bytes = SerializeModel(*MakeModel(), Provenance());
  // Every 97th byte position, one at a time, each bit pattern flipped.
  for (std::size_t pos = 0; pos < bytes.size(); pos += 97) {
    std::string bad = bytes;
    bad[pos] = static_cast<char>(bad[pos] ^ 0x5a);
    EXPECT_THROW(ParseModel(bad), ModelFileError) << "byte " << pos;
  }
  std::string bad = bytes;
  bad[bytes.size() - 100] = static_cast<char>(bad[bytes.size() - 100] ^ 0x01);
  ExpectError(bad, "checksum");
}

TEST(ModelFileTest, AMeanFunctionModelRoundTripsAsFormat3AndEarlierFormatsCannotClaimOne) {
  const auto data = testing::MakeSyntheticData(50);
  const std::unique_ptr<RockMotionModel> zero = MakeModel();
  OutputHyperparameters hs;
  for (int j = 0; j < 3; ++j) hs[j] = zero->hyperparameters(j);
  std::string error;
  const auto model = RockMotionModel::Create(data.inputs, data.outputs, hs, &error, MeanFunction::kBucketKinematic);
  ASSERT_TRUE(model) << error;
  const std::string bytes = SerializeModel(*model, Provenance());
  const LoadedModel loaded = ParseModel(bytes);
  EXPECT_EQ(loaded.format_version, kMeanFunctionModelFormatVersion);
  EXPECT_EQ(loaded.model->mean_function(), MeanFunction::kBucketKinematic);
  EXPECT_EQ(loaded.model->training_outputs(), data.outputs);  // y itself, not the residuals
  const auto query = testing::MakeSyntheticData(9, 42);
  BatchPrediction a, b, z;
  ASSERT_TRUE(model->Predict(query.inputs, true, a).ok);
  ASSERT_TRUE(loaded.model->Predict(query.inputs, true, b).ok);
  ASSERT_TRUE(zero->Predict(query.inputs, true, z).ok);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.mean_gradient, b.mean_gradient);
  EXPECT_EQ(a.variance, b.variance);
  EXPECT_GT((a.mean - z.mean).cwiseAbs().maxCoeff(), 1e-4);  // the mean is really there
  // The zero-mean model still writes format 1 (older readers read it).
  EXPECT_EQ(ParseModel(SerializeModel(*zero, Provenance())).format_version, kModelFormatVersion);

  rockex::model::ModelFile file;
  ASSERT_TRUE(file.ParseFromString(bytes));
  file.set_format_version(kSparseModelFormatVersion);
  ExpectError(file.SerializeAsString(), "says it has a mean function");
  rockex::model::ModelBody body;
  ASSERT_TRUE(body.ParseFromString(file.body()));
  body.set_mean_function(static_cast<rockex::model::MeanFunction>(7));
  file.set_format_version(kMeanFunctionModelFormatVersion);
  file.set_body(body.SerializeAsString());
  file.set_body_fnv1a64(Fnv1a64(file.body()));
  ExpectError(file.SerializeAsString(), "mean function 7 is not supported");
}

TEST(ModelFileTest, WrongVersionAndMagicAreErrors) {
  rockex::model::ModelFile file;
  ASSERT_TRUE(file.ParseFromString(SerializeModel(*MakeModel(), Provenance())));
  file.set_format_version(kMeanFunctionModelFormatVersion + 1);
  ExpectError(file.SerializeAsString(), "format version 4 is not supported");
  file.set_format_version(0);
  ExpectError(file.SerializeAsString(), "format version 0 is not supported");
  file.set_format_version(kModelFormatVersion);
  file.set_magic("something else");
  ExpectError(file.SerializeAsString(), "bad magic");
  ExpectError("this is not a model file at all", "not a rockex model");
}

TEST(ModelFileTest, InconsistentBodyIsAnError) {
  const Sealed sealed(SerializeModel(*MakeModel(), Provenance()));
  const rockex::model::ModelBody& body = sealed.body;
  auto reseal = [&](const rockex::model::ModelBody& b) { return sealed.Reseal(b); };
  rockex::model::ModelBody b = body;
  b.set_training_size(51);
  ExpectError(reseal(b), "training inputs have the wrong size");
  b = body;
  b.mutable_outputs(1)->set_noise_variance(-1.0);
  ExpectError(reseal(b), "noise variance");
  b = body;
  b.set_training_inputs(3, std::numeric_limits<double>::infinity());
  ExpectError(reseal(b), "not finite");
  b = body;
  b.mutable_outputs(2)->mutable_length_scales()->RemoveLast();
  ExpectError(reseal(b), "8 length scales");
}

TEST(ModelFileTest, VarianceCalibrationRoundTripsAndIsChecked) {
  const auto model = MakeModel();
  ASSERT_TRUE(model);
  model->CalibrateVariances();
  ASSERT_TRUE(model->variance_calibrated());
  const std::string bytes = SerializeModel(*model, Provenance());
  const LoadedModel loaded = ParseModel(bytes);
  ASSERT_TRUE(loaded.model->variance_calibrated());
  for (int j = 0; j < 3; ++j) {
    const VarianceCalibration& a = model->output_gp(j).variance_calibration();
    const VarianceCalibration& b = loaded.model->output_gp(j).variance_calibration();
    EXPECT_EQ(a.scores, b.scores);
    EXPECT_EQ(a.prior_weight, b.prior_weight);
    EXPECT_EQ(a.bandwidth, b.bandwidth);
  }
  const auto query = testing::MakeSyntheticData(5, 9);
  BatchPrediction p, q;
  ASSERT_TRUE(model->Predict(query.inputs, true, p).ok);
  ASSERT_TRUE(loaded.model->Predict(query.inputs, true, q).ok);
  EXPECT_EQ(p.variance, q.variance);
  EXPECT_EQ(p.variance_gradient, q.variance_gradient);
  // An uncalibrated model's variance differs: the calibration is really used.
  BatchPrediction plain;
  ASSERT_TRUE(MakeModel()->Predict(query.inputs, false, plain).ok);
  EXPECT_NE(plain.variance, p.variance);
  EXPECT_EQ(plain.mean, p.mean);

  const Sealed sealed(bytes);
  const rockex::model::ModelBody& body = sealed.body;
  auto reseal = [&](const rockex::model::ModelBody& b) { return sealed.Reseal(b); };
  rockex::model::ModelBody b = body;
  b.mutable_outputs(0)->mutable_calibration_scores()->RemoveLast();
  ExpectError(reseal(b), "wrong number of calibration scores");
  b = body;
  b.mutable_outputs(1)->set_calibration_scores(4, -2.0);
  ExpectError(reseal(b), "variance calibration");
  b = body;
  b.mutable_outputs(2)->set_calibration_bandwidth(0.0);
  ExpectError(reseal(b), "bandwidth");
  b = body;
  b.mutable_outputs(2)->clear_calibration_scores();
  ExpectError(reseal(b), "some outputs only");
}

TEST(ModelFileTest, MissingFileIsAnError) {
  EXPECT_THROW(LoadModelFile("/nonexistent/dir/model.pb"), ModelFileError);
}

// A directory is named as one, not read as an empty model file.
TEST(ModelFileTest, ADirectoryIsNamedAsOne) {
  try {
    LoadModelFile(::testing::TempDir());
    ADD_FAILURE() << "a directory loaded";
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
}

// A string from the file (the kernel name) is quoted short and escaped.
TEST(ModelFileTest, StringsFromTheFileAreQuotedShortAndEscaped) {
  const Sealed sealed(SerializeModel(*MakeModel(), Provenance()));
  rockex::model::ModelBody b = sealed.body;
  b.set_kernel("\x1b]0;pwned\x07" + std::string(100000, 'k'));
  try {
    ParseModel(sealed.Reseal(b));
    ADD_FAILURE() << "parsed";
  } catch (const ModelFileError& e) {
    const std::string what = e.what();
    EXPECT_LT(what.size(), 200u) << what.substr(0, 300);
    EXPECT_NE(what.find("kernel '\\x1b]0;pwned\\x07kkk"), std::string::npos) << what;
    EXPECT_NE(what.find("(100010 bytes)"), std::string::npos) << what;
    for (const char c : what) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << static_cast<int>(c);
  }
}

}  // namespace
}  // namespace rockex::gp
