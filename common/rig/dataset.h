// The training dataset CSV (ARCHITECTURE.md "Dataset columns"): one row per
// step, header exactly
//   x_rb,z_rb,theta_r,theta_b,lambda_r,phi,dL_b,dtheta_b,dx_rb,dz_rb,dtheta_r
// optionally followed by ",episode,rock_id" (episode an integer, rock_id a
// string without commas). SI units, radians.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rockex::rig {

// A dataset (or input file) that cannot be used. line() is the 1-based line
// of the file the problem is on (1 = header), 0 when it is not about one line
// (missing file, too few rows).
class DatasetError : public std::runtime_error {
 public:
  DatasetError(const std::string& source, int line, const std::string& reason);
  int line() const { return line_; }
  const std::string& reason() const { return reason_; }

 private:
  int line_;
  std::string reason_;
};

struct Dataset {
  Eigen::MatrixXd inputs;             // N x 8: xi
  Eigen::MatrixXd outputs;            // N x 3: y
  std::vector<std::int64_t> episode;  // N, or empty when the file has no episode/rock_id columns
  std::vector<std::string> rock_id;   // likewise
  std::string content_hash;           // "fnv1a64:<hex>" of the file bytes (empty when built in memory)
  Eigen::Index size() const { return inputs.rows(); }
  bool has_episodes() const { return !episode.empty(); }
};

// Parses CSV text. Rejects, with the line number: a wrong header, a wrong
// number of cells, an empty or non-numeric cell, NaN or infinity, a
// non-integer episode; and fewer than `min_rows` data rows (line 0). Blank
// lines are skipped; "\r\n" line ends are accepted. `source` names the text in
// messages. Throws DatasetError.
Dataset ParseDataset(std::string_view text, const std::string& source = "dataset", Eigen::Index min_rows = 1);
// Reads the file `path` (DatasetError, line 0, if it cannot be read) and parses it.
Dataset ReadDataset(const std::string& path, Eigen::Index min_rows = 1);

// CSV text with the header above (and episode,rock_id when the dataset has
// them), doubles printed with %.17g so a round trip is exact. Throws
// std::invalid_argument on inconsistent sizes.
std::string FormatDataset(const Dataset& dataset);
// Writes FormatDataset to `path`; throws DatasetError on I/O failure.
void WriteDataset(const Dataset& dataset, const std::string& path);

// An input-only CSV (rockex predict): header exactly the first 8 dataset
// columns, n x 8 numbers. Same checks as ParseDataset; throws DatasetError.
Eigen::MatrixXd ParseInputs(std::string_view text, const std::string& source = "inputs", Eigen::Index min_rows = 1);
Eigen::MatrixXd ReadInputs(const std::string& path, Eigen::Index min_rows = 1);

// The first `n` rows of `dataset` (all of it when n >= its size), episode and
// rock_id columns included; content_hash empty (it is no file's bytes).
// Throws std::invalid_argument when n < 0. `rockex learn` uses it to train
// random-collection models of the same sizes as its learned ones.
Dataset FirstRows(const Dataset& dataset, Eigen::Index n);

// The header line (no newline) of a full dataset, and of an input file.
std::string DatasetHeader(bool with_episode_columns);
std::string InputsHeader();

}  // namespace rockex::rig
