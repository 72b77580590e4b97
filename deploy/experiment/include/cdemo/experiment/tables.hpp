#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdemo/util/statistics.hpp"

// The experiment's results: per (case, configuration) cells of trials as the robots
// report them (robot_agent --results JSON), Table I, the honest metrics and the
// verdict of docs/algorithms.md ("How a result is judged").
namespace cdemo::experiment {

struct Trial {
  int index = 0;
  std::string outcome;  // goal, out, own_goal, missed, timeout
  double time_s = 0.0;
  double time_limit_s = 0.0;  // the trial's limit: a failure counts as this
  int fouls = 0;
  int corrections_used = 0;
  std::string first_choice;    // "shoot", "slot N" or ""
  std::string stuck_cause{};   // a timeout's cause ("stuck: no ball seen for 212 s", ...)
  int deadline_fallbacks = 0;  // decisions taken without the teacher's answer (demo)
  int decisions = 0;           // decision points met
  int teacher_answers = 0;     // of them, decided by the teacher's answer (demo, ask)
};

struct Cell {
  std::string scenario;
  std::string mode;  // the configuration's label: HA, HA+CD, ...
  std::vector<Trial> trials;
};

// Which way the first kick went: "shoot", "left", "right" or "ahead" (slot N/2),
// from "slot N" with N slots; "" when none.
[[nodiscard]] std::string first_direction(const std::string& first_choice, int slot_count = 15);

struct CellStats {
  int n = 0;
  int goals = 0;
  util::Proportion success;          // Wilson 95%
  util::MeanInterval goal_time_s;    // over goals only: the paper's measure
  util::MeanInterval time_s;         // time to goal, failures counted at the trial's limit
  util::MeanInterval fouls;          // per trial
  std::map<std::string, int> first;  // first_direction -> trials
  int timeouts = 0;
  int stuck = 0;  // timeouts whose cause is a loop ("stuck: ...")
  // Raw per-trial figures, for two-sample comparisons.
  std::vector<double> times;
  std::vector<double> foul_counts;
  std::vector<double> goal_times;
};

// Statistics over the first `limit` trials (all when limit is 0).
[[nodiscard]] CellStats cell_stats(const Cell& cell, std::size_t limit = 0);

enum class Verdict { kBetter, kWorse, kNoDifference, kUndecided };
[[nodiscard]] std::string_view to_string(Verdict verdict);

struct Comparison {
  Verdict verdict = Verdict::kUndecided;
  util::MeanInterval time_difference_s;  // configuration minus HA (Welch 95%)
  util::MeanInterval foul_difference;    // per trial, configuration minus HA (Welch 95%)
  bool time_intervals_apart = false;     // the two cells' 95% intervals do not overlap
  bool fouls_significantly_higher = false;
  bool success_significantly_lower = false;  // Wilson intervals apart, below HA's
  std::string text;
};

// The rule of docs/algorithms.md: better when the time-with-failures intervals are
// apart in its favour and neither fouls rise nor success falls significantly; worse
// when the time is significantly longer (Welch), fouls significantly higher or success
// significantly lower; otherwise no significant difference.
[[nodiscard]] Comparison compare(const CellStats& baseline, const CellStats& other);

// Parses a robot_agent --results file's JSON; throws std::runtime_error naming the
// missing field. `label` names the configuration (default: the file's mode).
[[nodiscard]] Cell cell_from_results(const nlohmann::json& results, const std::string& label = "");

// Table I: the first `rows` trials per case and configuration as m:ss with outcome
// marks, then mean and std over the successful ones among them (as the paper).
[[nodiscard]] std::string format_table_one(const std::vector<Cell>& cells, std::size_t rows);

// Per case and configuration over all trials: success, mean goal time, time with
// failures at the limit, fouls per trial, first kicks, and the verdict against the
// case's first configuration (HA).
[[nodiscard]] std::string format_intervals(const std::vector<Cell>& cells);

// The same as JSON, one object per cell.
[[nodiscard]] nlohmann::json cells_to_json(const std::vector<Cell>& cells);

// One demonstration session as the report shows it beside the others (demo mode asks
// at every decision point, ask mode only where the stored corrections are not
// decisive): what the teacher was asked and gave, and the verdicts of what it taught.
struct TeachingSummary {
  std::string mode;          // the demo robots' mode: "demo" or "ask"
  std::string label;         // of its HA+CD cells ("HA+CD", "HA+CD ask")
  std::size_t trials = 0;    // demonstration trials
  double simulated_s = 0.0;  // their simulated time
  std::size_t decisions = 0;
  std::size_t questions = 0;  // decisions the robots asked the teacher about
  std::size_t alone = 0;      // decisions they took without asking
  std::size_t answers = 0;    // questions the teacher answered (the rest fell back)
  std::size_t action_corrections = 0;
  std::size_t direction_corrections = 0;
  [[nodiscard]] std::size_t corrections() const {
    return action_corrections + direction_corrections;
  }
  // Answers that were no correction; 0 when the store holds fewer revisions than the
  // answers (a store that came with corrections of its own).
  [[nodiscard]] std::size_t approvals() const {
    return answers > corrections() ? answers - corrections() : 0;
  }
};

// Sums a demonstration's robot cells into `summary` (trials, time, decisions,
// questions, alone, answers).
void add_demo_cell(TeachingSummary& summary, const Cell& demo_cell);

// Per teaching: trials, simulated time, questions, decisions alone, approvals,
// corrections, and per case the verdict of its HA+CD cells against HA with their
// first kicks (from `cells`, as format_intervals judges them).
[[nodiscard]] std::string format_teachings(const std::vector<TeachingSummary>& teachings,
                                           const std::vector<Cell>& cells);
[[nodiscard]] nlohmann::json teachings_to_json(const std::vector<TeachingSummary>& teachings,
                                               const std::vector<Cell>& cells);

// One CSV row per trial.
[[nodiscard]] std::string trials_csv(const std::vector<Cell>& cells);
// One CSV field, quoted (RFC 4180) when it holds a comma, a quote or a line end.
[[nodiscard]] std::string csv_field(const std::string& text);

}  // namespace cdemo::experiment
