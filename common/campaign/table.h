// The cells of a Table II (`rockex reproduce table2`): one per controller
// variant and condition, summarised from that campaign's trials.csv. No DDS,
// no I/O (the caller reads the files).
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "campaign/plan.h"

namespace rockex::campaign {

// What a table needs of one trials.csv row (the campaign writes more).
struct TrialOutcome {
  int trial = 0;
  std::string rock_id;
  bool success = false;
  bool aborted = false;  // a service died: not judged, not in the rate
  std::string reason;    // the verdict's reason ("captured", "rock not in the bucket; ...")
  int steps = -1;        // control steps the trial took (-1: no 'steps' column)
};

// Parses a campaign's trials.csv text (columns by header name: trial,
// rock_id, success, aborted, reason; steps when present). Throws std::invalid_argument naming
// `source` and the line for a missing column, a short row or a success cell
// that is not 0 or 1.
std::vector<TrialOutcome> ParseTrialsCsv(std::string_view text, const std::string& source);

struct RockRate {
  int trials = 0, successes = 0;
};

struct CellSummary {
  int trials = 0;     // judged trials (aborted ones excluded)
  int successes = 0;
  int aborted = 0;
  Interval wilson;    // Wilson95(successes, trials); [0, 0] when no trial was judged
  // Failed trials by FailureCategory of their reason.
  std::map<std::string, int> failures;
  std::map<std::string, RockRate> per_rock;  // judged trials by rock
  double rate() const { return trials > 0 ? static_cast<double>(successes) / trials : 0.0; }
};

// A failure reason without its numbers: the verdict's part, and the
// controller's part up to its first ':' in parentheses, e.g.
// "controller did not finish the scoop; rock too far: r_R 0.31 m > 0.30 m"
// -> "controller did not finish the scoop (rock too far)".
std::string FailureCategory(const std::string& reason);

CellSummary Summarize(const std::vector<TrialOutcome>& trials);

// "0.80 (16/20) [0.58, 0.92]"; "-" when no trial was judged.
std::string FormatCell(const CellSummary& cell);

// A trial (same index, so the same seeded scenario) judged in two cells
// with different verdicts.
struct TrialDifference {
  TrialOutcome a, b;
};
// Every trial judged (not aborted) in both `a` and `b` whose success
// differs, by trial index. Trials only one cell has are not compared.
std::vector<TrialDifference> DifferingTrials(const std::vector<TrialOutcome>& a, const std::vector<TrialOutcome>& b);

// "S (12 steps)" for a success, else the reason: "rock not in the bucket;
// scoop complete (17 steps)" (no steps part when unknown).
std::string FormatVerdict(const TrialOutcome& t);

// The paper's Table II success rate of its GP controller for a condition
// (Sotiropoulos & Asada 2020): 1.00, 0.90, 0.85.
double PaperRate(Condition c);

}  // namespace rockex::campaign
