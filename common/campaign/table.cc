#include "campaign/table.h"

#include <cstdio>
#include <stdexcept>

#include "util/csv.h"

namespace rockex::campaign {

std::vector<TrialOutcome> ParseTrialsCsv(std::string_view text, const std::string& source) {
  std::vector<TrialOutcome> out;
  std::size_t pos = 0;
  int line_no = 0;
  std::map<std::string, std::size_t> col;
  auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    const std::size_t end = text.find('\n', pos);
    line = text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
    pos = end == std::string_view::npos ? text.size() : end + 1;
    ++line_no;
    return true;
  };
  auto fail = [&](const std::string& why) {
    throw std::invalid_argument(source + ":" + std::to_string(line_no) + ": " + why);
  };
  std::string_view line;
  if (!next_line(line)) fail("empty (no header)");
  const auto header = util::SplitCsvLine(line);
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* name : {"trial", "rock_id", "success", "aborted", "reason"}) {
    if (!col.count(name)) fail(std::string("no column '") + name + "'");
  }
  while (next_line(line)) {
    if (line.empty() || line == "\r") continue;
    const auto cells = util::SplitCsvLine(line);
    if (cells.size() < header.size()) fail("short row (" + std::to_string(cells.size()) + " of " +
                                           std::to_string(header.size()) + " cells)");
    TrialOutcome t;
    try {
      t.trial = std::stoi(cells[col["trial"]]);
    } catch (const std::exception&) {
      fail("trial '" + cells[col["trial"]] + "' is not a number");
    }
    t.rock_id = cells[col["rock_id"]];
    const std::string& s = cells[col["success"]];
    if (s != "0" && s != "1") fail("success '" + s + "' is not 0 or 1");
    t.success = s == "1";
    t.aborted = !cells[col["aborted"]].empty();
    t.reason = cells[col["reason"]];
    if (col.count("steps") && !cells[col["steps"]].empty()) {
      try {
        t.steps = std::stoi(cells[col["steps"]]);
      } catch (const std::exception&) {
        fail("steps '" + cells[col["steps"]] + "' is not a number");
      }
    }
    out.push_back(std::move(t));
  }
  return out;
}

std::string FailureCategory(const std::string& reason) {
  const auto sep = reason.find("; ");
  if (sep == std::string::npos) return reason;
  const std::string detail = reason.substr(sep + 2);
  return reason.substr(0, sep) + " (" + detail.substr(0, detail.find(':')) + ")";
}

CellSummary Summarize(const std::vector<TrialOutcome>& trials) {
  CellSummary c;
  for (const auto& t : trials) {
    if (t.aborted) {
      ++c.aborted;
      continue;
    }
    ++c.trials;
    auto& rock = c.per_rock[t.rock_id];
    ++rock.trials;
    if (t.success) {
      ++c.successes;
      ++rock.successes;
    } else {
      ++c.failures[FailureCategory(t.reason)];
    }
  }
  if (c.trials > 0) c.wilson = Wilson95(c.successes, c.trials);
  return c;
}

std::string FormatCell(const CellSummary& cell) {
  if (cell.trials == 0) return "-";
  char b[96];
  std::snprintf(b, sizeof b, "%.2f (%d/%d) [%.2f, %.2f]", cell.rate(), cell.successes, cell.trials, cell.wilson.low,
                cell.wilson.high);
  return b;
}

std::vector<TrialDifference> DifferingTrials(const std::vector<TrialOutcome>& a, const std::vector<TrialOutcome>& b) {
  std::map<int, const TrialOutcome*> by_trial;
  for (const auto& t : b) {
    if (!t.aborted) by_trial[t.trial] = &t;
  }
  std::map<int, TrialDifference> out;
  for (const auto& t : a) {
    if (t.aborted) continue;
    const auto it = by_trial.find(t.trial);
    if (it != by_trial.end() && it->second->success != t.success) out[t.trial] = {t, *it->second};
  }
  std::vector<TrialDifference> v;
  for (auto& [trial, d] : out) v.push_back(std::move(d));
  return v;
}

std::string FormatVerdict(const TrialOutcome& t) {
  std::string s = t.success ? "S" : t.reason;
  if (t.steps >= 0) s += " (" + std::to_string(t.steps) + " steps)";
  return s;
}

double PaperRate(Condition c) {
  switch (c) {
    case Condition::kTrainRocksFlat: return 1.00;
    case Condition::kOtherRocksFlat: return 0.90;
    case Condition::kTrainRocksDisturbed: return 0.85;
  }
  return 0.0;
}

}  // namespace rockex::campaign
