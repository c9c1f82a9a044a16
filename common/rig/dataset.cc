// Dataset CSV reading and writing (see dataset.h).
#include "rig/dataset.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gp/fnv1a.h"
#include "gp/predictor.h"
#include "util/quote.h"

namespace rockex::rig {
namespace {

constexpr int kNumericColumns = gp::kInputDim + gp::kOutputDim;

std::string Join(std::vector<std::string_view> names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += ',';
    s += names[i];
  }
  return s;
}

std::vector<std::string_view> SplitCells(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(line.substr(start));
      return cells;
    }
    cells.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

double ParseNumber(std::string_view cell, const std::string& source, int line, std::string_view column) {
  const std::string_view t = Trim(cell);
  if (t.empty()) throw DatasetError(source, line, "empty cell in column " + std::string(column));
  // strtod accepts what from_chars does and more ("nan", "inf", hex): parse,
  // then refuse what is not a finite decimal number.
  const std::string s(t);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) {
    throw DatasetError(source, line,
                       "column " + std::string(column) + ": " + util::QuotePrefix(s) + " is not a number");
  }
  if (!std::isfinite(v)) {
    throw DatasetError(source, line,
                       "column " + std::string(column) + ": " + util::QuotePrefix(s) + " is not finite");
  }
  return v;
}

// Iterates over the lines of `text`, skipping blank ones; fn(line_number, line).
template <typename Fn>
void ForEachLine(std::string_view text, Fn&& fn) {
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    ++line_no;
    std::string_view line = text.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = nl + 1;
    if (Trim(line).empty()) continue;
    fn(line_no, line);
  }
}

std::string ReadFile(const std::string& path) {
  // An ifstream opens a directory and reads it as empty ("no header").
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw DatasetError(path, 0, "is a directory, not a CSV file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw DatasetError(path, 0, "cannot open file");
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw DatasetError(path, 0, "cannot read file");
  return ss.str();
}

// Parses rows of `num_numeric` numbers (plus optional episode,rock_id) after
// the header, whose accepted forms are `header` and `header + ",episode,rock_id"`.
struct Parsed {
  std::vector<double> numbers;  // row-major
  std::vector<std::int64_t> episode;
  std::vector<std::string> rock_id;
  bool has_extra = false;
  Eigen::Index rows = 0;
};

Parsed ParseTable(std::string_view text, const std::string& source, const std::vector<std::string_view>& names,
                  bool allow_extra, Eigen::Index min_rows) {
  const std::string header = Join(names);
  const std::string header_extra = header + ",episode,rock_id";
  Parsed p;
  bool seen_header = false;
  std::size_t expected_cells = names.size();
  ForEachLine(text, [&](int line_no, std::string_view line) {
    if (!seen_header) {
      std::string h;
      for (const auto cell : SplitCells(line)) h += (h.empty() ? "" : ",") + std::string(Trim(cell));
      if (h == header) {
        p.has_extra = false;
      } else if (allow_extra && h == header_extra) {
        p.has_extra = true;
        expected_cells += 2;
      } else {
        throw DatasetError(source, line_no,
                           "wrong header " + util::QuotePrefix(line) + ", expected '" + header + "'" +
                               (allow_extra ? " (optionally followed by ',episode,rock_id')" : ""));
      }
      seen_header = true;
      return;
    }
    const auto cells = SplitCells(line);
    if (cells.size() != expected_cells) {
      throw DatasetError(source, line_no,
                         "has " + std::to_string(cells.size()) + " cells, expected " + std::to_string(expected_cells));
    }
    for (std::size_t c = 0; c < names.size(); ++c) p.numbers.push_back(ParseNumber(cells[c], source, line_no, names[c]));
    if (p.has_extra) {
      const std::string_view e = Trim(cells[names.size()]);
      std::int64_t episode = 0;
      const auto [ptr, ec] = std::from_chars(e.data(), e.data() + e.size(), episode);
      if (e.empty() || ec != std::errc() || ptr != e.data() + e.size()) {
        throw DatasetError(source, line_no, "column episode: " + util::QuotePrefix(e) + " is not an integer");
      }
      p.episode.push_back(episode);
      p.rock_id.emplace_back(Trim(cells[names.size() + 1]));
    }
    ++p.rows;
  });
  if (!seen_header) throw DatasetError(source, 1, "empty file: no header");
  if (p.rows < min_rows) {
    throw DatasetError(source, 0,
                       "too few rows: " + std::to_string(p.rows) + ", need at least " + std::to_string(min_rows));
  }
  return p;
}

std::vector<std::string_view> InputNames() { return {gp::kInputNames.begin(), gp::kInputNames.end()}; }

std::vector<std::string_view> DatasetNames() {
  std::vector<std::string_view> names = InputNames();
  names.insert(names.end(), gp::kOutputNames.begin(), gp::kOutputNames.end());
  return names;
}

void AppendDouble(std::string& s, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  s += buf;
}

}  // namespace

DatasetError::DatasetError(const std::string& source, int line, const std::string& reason)
    : std::runtime_error(source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + reason),
      line_(line),
      reason_(reason) {}

Dataset ParseDataset(std::string_view text, const std::string& source, Eigen::Index min_rows) {
  Parsed p = ParseTable(text, source, DatasetNames(), true, min_rows);
  Dataset d;
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> all(
      p.numbers.data(), p.rows, kNumericColumns);
  d.inputs = all.leftCols(gp::kInputDim);
  d.outputs = all.rightCols(gp::kOutputDim);
  d.episode = std::move(p.episode);
  d.rock_id = std::move(p.rock_id);
  d.content_hash = gp::Fnv1a64Hex(text);
  return d;
}

Dataset ReadDataset(const std::string& path, Eigen::Index min_rows) {
  return ParseDataset(ReadFile(path), path, min_rows);
}

std::string DatasetHeader(bool with_episode_columns) {
  return Join(DatasetNames()) + (with_episode_columns ? ",episode,rock_id" : "");
}

std::string InputsHeader() { return Join(InputNames()); }

std::string FormatDataset(const Dataset& dataset) {
  const Eigen::Index n = dataset.inputs.rows();
  if (dataset.inputs.cols() != gp::kInputDim || dataset.outputs.cols() != gp::kOutputDim ||
      dataset.outputs.rows() != n) {
    throw std::invalid_argument("FormatDataset: need N x 8 inputs and N x 3 outputs");
  }
  const bool extra = dataset.has_episodes();
  if (extra && (dataset.episode.size() != static_cast<std::size_t>(n) ||
                dataset.rock_id.size() != static_cast<std::size_t>(n))) {
    throw std::invalid_argument("FormatDataset: episode and rock_id must have one entry per row");
  }
  std::string s = DatasetHeader(extra) + "\n";
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int c = 0; c < gp::kInputDim; ++c) {
      AppendDouble(s, dataset.inputs(i, c));
      s += ',';
    }
    for (int c = 0; c < gp::kOutputDim; ++c) {
      AppendDouble(s, dataset.outputs(i, c));
      if (c + 1 < gp::kOutputDim) s += ',';
    }
    if (extra) {
      const std::string& id = dataset.rock_id[static_cast<std::size_t>(i)];
      if (id.find_first_of(",\n\r") != std::string::npos) {
        throw std::invalid_argument("FormatDataset: rock_id '" + id + "' contains a comma or newline");
      }
      s += ',' + std::to_string(dataset.episode[static_cast<std::size_t>(i)]) + ',' + id;
    }
    s += '\n';
  }
  return s;
}

Dataset FirstRows(const Dataset& dataset, Eigen::Index n) {
  if (n < 0) throw std::invalid_argument("FirstRows: n must be >= 0, not " + std::to_string(n));
  n = std::min(n, dataset.size());
  Dataset d;
  d.inputs = dataset.inputs.topRows(n);
  d.outputs = dataset.outputs.topRows(n);
  if (dataset.has_episodes()) {
    d.episode.assign(dataset.episode.begin(), dataset.episode.begin() + n);
    d.rock_id.assign(dataset.rock_id.begin(), dataset.rock_id.begin() + n);
  }
  return d;
}

void WriteDataset(const Dataset& dataset, const std::string& path) {
  const std::string text = FormatDataset(dataset);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw DatasetError(path, 0, "cannot open file for writing");
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
  f.close();
  if (!f) throw DatasetError(path, 0, "cannot write file");
}

Eigen::MatrixXd ParseInputs(std::string_view text, const std::string& source, Eigen::Index min_rows) {
  Parsed p = ParseTable(text, source, InputNames(), false, min_rows);
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(p.numbers.data(),
                                                                                                   p.rows, gp::kInputDim);
}

Eigen::MatrixXd ReadInputs(const std::string& path, Eigen::Index min_rows) {
  return ParseInputs(ReadFile(path), path, min_rows);
}

}  // namespace rockex::rig
