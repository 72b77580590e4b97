#include "cdemo/experiment/tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cdemo/util/progress.hpp"

namespace cdemo::experiment {
namespace {

std::string outcome_mark(const Trial& t) {
  std::string cell = util::format_minutes(t.time_s);
  if (t.outcome != "goal") {
    std::string o = t.outcome;
    std::replace(o.begin(), o.end(), '_', ' ');
    cell += " - " + o;
  }
  if (t.fouls > 0) cell += fmt::format(" ({}f)", t.fouls);
  return cell;
}

template <typename Field>
std::vector<std::string> distinct(const std::vector<Cell>& cells, Field field) {
  std::vector<std::string> out;
  for (const auto& c : cells) {
    if (std::find(out.begin(), out.end(), field(c)) == out.end()) out.push_back(field(c));
  }
  return out;
}

std::vector<std::string> scenarios_of(const std::vector<Cell>& cells) {
  return distinct(cells, [](const Cell& c) { return c.scenario; });
}

std::vector<std::string> modes_of(const std::vector<Cell>& cells) {
  return distinct(cells, [](const Cell& c) { return c.mode; });
}

const Cell* find(const std::vector<Cell>& cells, const std::string& scenario,
                 const std::string& mode) {
  for (const auto& c : cells) {
    if (c.scenario == scenario && c.mode == mode) return &c;
  }
  return nullptr;
}

std::string minutes_interval(const util::MeanInterval& m) {
  return fmt::format("{} [{}, {}]", util::format_minutes(m.mean), util::format_minutes(m.low),
                     util::format_minutes(m.high));
}

std::string first_kicks(const CellStats& s) {
  std::string out;
  for (const char* key : {"shoot", "left", "ahead", "right"}) {
    auto it = s.first.find(key);
    if (it == s.first.end() || s.n == 0) continue;
    out += fmt::format("{}{} {:.0f}%", out.empty() ? "" : " ", key, 100.0 * it->second / s.n);
  }
  return out.empty() ? "-" : out;
}

std::string comparison_text(const Comparison& c) {
  const double dt = c.time_difference_s.mean;
  std::string out = std::string(to_string(c.verdict));
  out += fmt::format(": {} by {:.0f} s [{:+.0f}, {:+.0f}]", dt <= 0 ? "faster" : "slower",
                     std::abs(dt), c.time_difference_s.low, c.time_difference_s.high);
  if (c.time_intervals_apart) out += ", intervals apart";
  if (c.fouls_significantly_higher) out += "; MORE FOULS";
  if (c.success_significantly_lower) out += "; LESS SUCCESS";
  return out;
}

}  // namespace

std::string first_direction(const std::string& first_choice, int slot_count) {
  if (first_choice == "shoot") return "shoot";
  if (first_choice.rfind("slot ", 0) != 0) return "";
  const int slot = std::stoi(first_choice.substr(5));
  // Slot 0 is the rightmost (docs/algorithms.md).
  if (slot == slot_count / 2) return "ahead";
  return slot > slot_count / 2 ? "left" : "right";
}

CellStats cell_stats(const Cell& cell, std::size_t limit) {
  CellStats s;
  const std::size_t n = limit == 0 ? cell.trials.size() : std::min(limit, cell.trials.size());
  s.n = static_cast<int>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Trial& t = cell.trials[i];
    const bool goal = t.outcome == "goal";
    if (goal) s.goal_times.push_back(t.time_s);
    // A failure counts as the whole time the trial had.
    s.times.push_back(goal ? t.time_s : std::max(t.time_s, t.time_limit_s));
    s.foul_counts.push_back(t.fouls);
    if (auto d = first_direction(t.first_choice); !d.empty()) ++s.first[d];
    if (t.outcome == "timeout") ++s.timeouts;
    if (t.stuck_cause.rfind("stuck:", 0) == 0) ++s.stuck;
  }
  s.goals = static_cast<int>(s.goal_times.size());
  s.success = util::wilson_interval(s.goals, s.n);
  s.goal_time_s = util::mean_interval(s.goal_times);
  s.time_s = util::mean_interval(s.times);
  s.fouls = util::mean_interval(s.foul_counts);
  return s;
}

std::string_view to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::kBetter:
      return "BETTER";
    case Verdict::kWorse:
      return "WORSE";
    case Verdict::kNoDifference:
      return "no significant difference";
    case Verdict::kUndecided:
      return "too few trials";
  }
  return "unknown";
}

Comparison compare(const CellStats& baseline, const CellStats& other) {
  Comparison c;
  if (baseline.n < 2 || other.n < 2) {
    c.text = std::string(to_string(c.verdict));
    return c;
  }
  c.time_difference_s = util::welch_difference(other.times, baseline.times);
  c.foul_difference = util::welch_difference(other.foul_counts, baseline.foul_counts);
  c.time_intervals_apart = other.time_s.high < baseline.time_s.low;
  c.fouls_significantly_higher = c.foul_difference.defined && c.foul_difference.low > 0.0;
  c.success_significantly_lower = other.success.high < baseline.success.low;
  const bool slower = c.time_difference_s.defined && c.time_difference_s.low > 0.0;
  if (slower || c.fouls_significantly_higher || c.success_significantly_lower) {
    c.verdict = Verdict::kWorse;
  } else if (c.time_intervals_apart) {
    c.verdict = Verdict::kBetter;
  } else {
    c.verdict = Verdict::kNoDifference;
  }
  c.text = comparison_text(c);
  return c;
}

Cell cell_from_results(const nlohmann::json& j, const std::string& label) {
  Cell cell;
  for (const char* key : {"scenario", "mode", "trials"}) {
    if (!j.contains(key)) throw std::runtime_error(std::string("results: missing '") + key + "'");
  }
  cell.scenario = j["scenario"].get<std::string>();
  cell.mode = label.empty() ? j["mode"].get<std::string>() : label;
  for (const auto& t : j["trials"]) {
    Trial trial;
    trial.index = t.at("trial").get<int>();
    trial.outcome = t.at("outcome").get<std::string>();
    trial.time_s = t.at("time_s").get<double>();
    trial.time_limit_s = t.value("time_limit_s", trial.time_s);
    trial.fouls = t.at("fouls").get<int>();
    trial.corrections_used = t.at("corrections_used").get<int>();
    trial.deadline_fallbacks = t.value("deadline_fallbacks", 0);
    trial.decisions = t.value("decisions", 0);
    trial.teacher_answers = t.value("teacher_answers", 0);
    trial.first_choice = t.value("first_choice", std::string());
    trial.stuck_cause = t.value("stuck_cause", std::string());
    cell.trials.push_back(trial);
  }
  return cell;
}

std::string format_table_one(const std::vector<Cell>& cells, std::size_t rows) {
  const auto scenarios = scenarios_of(cells);
  const auto modes = modes_of(cells);
  constexpr int kWidth = 19;
  const int case_width = kWidth * static_cast<int>(modes.size());
  std::string out = "TABLE I. Elapsed times during trials (m:ss; f = fouls)\n";
  out += fmt::format("{:<6}", "");
  for (const auto& s : scenarios) out += fmt::format("{:^{}}", s, case_width);
  out += fmt::format("\n{:<6}", "Trial");
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    for (const auto& m : modes) out += fmt::format("{:<{}}", m, kWidth);
  }
  out += "\n";
  for (std::size_t r = 0; r < rows; ++r) {
    out += fmt::format("{:<6}", r + 1);
    for (const auto& s : scenarios) {
      for (const auto& m : modes) {
        const Cell* c = find(cells, s, m);
        const std::string text =
            c != nullptr && r < c->trials.size() ? outcome_mark(c->trials[r]) : "";
        out += fmt::format("{:<{}}", text, kWidth);
      }
    }
    out += "\n";
  }
  for (const char* row : {"mean", "std"}) {
    out += fmt::format("{:<6}", row);
    for (const auto& s : scenarios) {
      for (const auto& m : modes) {
        const Cell* c = find(cells, s, m);
        std::string text = "-";
        if (c != nullptr) {
          const auto st = cell_stats(*c, rows);
          if (st.goals > 0) {
            const auto ms = util::mean_and_std(st.goal_times);
            text = util::format_minutes(std::string(row) == "mean" ? ms.mean : ms.std);
          }
        }
        out += fmt::format("{:<{}}", text, kWidth);
      }
    }
    out += "\n";
  }
  return out;
}

// Rows of cells, each column as wide as its widest cell and two spaces apart.
std::string aligned(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    widths.resize(std::max(widths.size(), row.size()), 0);
    for (std::size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], row[i].size());
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) {
      line += i + 1 < row.size() ? fmt::format("{:<{}}  ", row[i], widths[i]) : row[i];
    }
    out += line + "\n";
  }
  return out;
}

// Three tables and the verdicts, so that each line fits 80 columns (the one wide table
// wrapped at 80): success and goal time; time with failures at the limit and fouls; the
// first kicks; then each configuration against the case's first.
std::string format_intervals(const std::vector<Cell>& cells) {
  std::vector<std::vector<std::string>> outcomes{
      {"case", "config", "n", "stuck", "success", "goal time (goals)"}};
  std::vector<std::vector<std::string>> costs{
      {"case", "config", "time, fail = limit", "fouls/trial"}};
  std::vector<std::vector<std::string>> kicks{{"case", "config", "first kick"}};
  std::string verdicts;
  for (const auto& s : scenarios_of(cells)) {
    const auto modes = modes_of(cells);
    const Cell* baseline = find(cells, s, modes.front());
    for (const auto& m : modes) {
      const Cell* c = find(cells, s, m);
      if (c == nullptr) continue;
      const auto st = cell_stats(*c);
      outcomes.push_back({s, c->mode, std::to_string(st.n), std::to_string(st.stuck),
                          fmt::format("{:.0f}% [{:.0f},{:.0f}]", 100 * st.success.rate,
                                      100 * st.success.low, 100 * st.success.high),
                          minutes_interval(st.goal_time_s)});
      costs.push_back(
          {s, c->mode, minutes_interval(st.time_s),
           fmt::format("{:.2f} [{:.2f},{:.2f}]", st.fouls.mean, st.fouls.low, st.fouls.high)});
      kicks.push_back({s, c->mode, first_kicks(st)});
      if (c != baseline && baseline != nullptr) {
        const std::string against = s + " " + c->mode + " vs " + baseline->mode + ":";
        const std::string text = compare(cell_stats(*baseline), st).text;
        verdicts += against + (against.size() + 1 + text.size() <= 80 ? " " : "\n  ") + text + "\n";
      }
    }
  }
  return aligned(outcomes) + "\n" + aligned(costs) + "\n" + aligned(kicks) +
         (verdicts.empty() ? "" : "\n" + verdicts);
}

void add_demo_cell(TeachingSummary& summary, const Cell& demo_cell) {
  for (const auto& t : demo_cell.trials) {
    ++summary.trials;
    summary.simulated_s += t.time_s;
    const auto asked = static_cast<std::size_t>(t.teacher_answers + t.deadline_fallbacks);
    const auto decisions = static_cast<std::size_t>(t.decisions);
    summary.decisions += decisions;
    summary.questions += asked;
    summary.alone += decisions > asked ? decisions - asked : 0;
    summary.answers += static_cast<std::size_t>(t.teacher_answers);
  }
}

namespace {

// A teaching's verdict on one case: against the case's HA cell, with the first kicks.
struct CaseVerdict {
  std::string verdict;  // "" when the case has no such cells
  std::string first_kicks;
  Comparison comparison;
};

CaseVerdict case_verdict(const std::vector<Cell>& cells, const std::string& scenario,
                         const std::string& label) {
  const Cell* baseline = find(cells, scenario, "HA");
  const Cell* taught = find(cells, scenario, label);
  if (baseline == nullptr || taught == nullptr) return {};
  const auto stats = cell_stats(*taught);
  CaseVerdict out;
  out.comparison = compare(cell_stats(*baseline), stats);
  out.verdict = std::string(to_string(out.comparison.verdict));
  out.first_kicks = first_kicks(stats);
  return out;
}

}  // namespace

std::string format_teachings(const std::vector<TeachingSummary>& teachings,
                             const std::vector<Cell>& cells) {
  std::vector<std::vector<std::string>> rows{{"teaching", "trials", "simulated", "decisions",
                                              "questions", "alone", "approvals", "corrections"}};
  for (const auto& t : teachings) {
    rows.push_back({t.mode, std::to_string(t.trials), util::format_minutes(t.simulated_s),
                    std::to_string(t.decisions), std::to_string(t.questions),
                    std::to_string(t.alone), std::to_string(t.approvals()),
                    fmt::format("{} ({} + {})", t.corrections(), t.action_corrections,
                                t.direction_corrections)});
  }
  std::vector<std::vector<std::string>> verdicts{
      {"case", "teaching", "config", "verdict vs HA", "first kick"}};
  for (const auto& s : scenarios_of(cells)) {
    for (const auto& t : teachings) {
      const auto v = case_verdict(cells, s, t.label);
      if (v.verdict.empty()) continue;
      verdicts.push_back({s, t.mode, t.label, v.verdict, v.first_kicks});
    }
  }
  return aligned(rows) + "\n" + aligned(verdicts);
}

nlohmann::json teachings_to_json(const std::vector<TeachingSummary>& teachings,
                                 const std::vector<Cell>& cells) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& t : teachings) {
    nlohmann::json verdicts = nlohmann::json::object();
    for (const auto& s : scenarios_of(cells)) {
      const auto v = case_verdict(cells, s, t.label);
      if (v.verdict.empty()) continue;
      verdicts[s] = {{"verdict", v.verdict},
                     {"time_difference_s", v.comparison.time_difference_s.mean},
                     {"first_kicks", v.first_kicks}};
    }
    out.push_back({{"mode", t.mode},
                   {"label", t.label},
                   {"trials", t.trials},
                   {"simulated_s", t.simulated_s},
                   {"decisions", t.decisions},
                   {"questions", t.questions},
                   {"decided_alone", t.alone},
                   {"answers", t.answers},
                   {"approvals", t.approvals()},
                   {"corrections", t.corrections()},
                   {"action_corrections", t.action_corrections},
                   {"direction_corrections", t.direction_corrections},
                   {"verdicts", verdicts}});
  }
  return out;
}

nlohmann::json cells_to_json(const std::vector<Cell>& cells) {
  auto interval = [](const util::MeanInterval& m) {
    return nlohmann::json{{"mean", m.mean}, {"ci95", {m.low, m.high}}};
  };
  nlohmann::json out = nlohmann::json::array();
  const auto modes = modes_of(cells);
  for (const auto& c : cells) {
    const auto s = cell_stats(c);
    nlohmann::json cell{
        {"case", c.scenario},
        {"config", c.mode},
        {"n", s.n},
        {"goals", s.goals},
        {"success_rate", {{"rate", s.success.rate}, {"ci95", {s.success.low, s.success.high}}}},
        {"goal_time_s", interval(s.goal_time_s)},
        {"time_failures_at_limit_s", interval(s.time_s)},
        {"fouls_per_trial", interval(s.fouls)},
        {"timeouts", s.timeouts},
        {"stuck", s.stuck},
        {"first_kick", s.first}};
    const Cell* baseline = find(cells, c.scenario, modes.front());
    if (baseline != nullptr && baseline != &c) {
      const auto cmp = compare(cell_stats(*baseline), s);
      cell["verdict"] = {{"against", baseline->mode},
                         {"verdict", std::string(to_string(cmp.verdict))},
                         {"time_difference_s", interval(cmp.time_difference_s)},
                         {"foul_difference", interval(cmp.foul_difference)},
                         {"time_intervals_apart", cmp.time_intervals_apart},
                         {"fouls_significantly_higher", cmp.fouls_significantly_higher},
                         {"success_significantly_lower", cmp.success_significantly_lower}};
    }
    out.push_back(cell);
  }
  return out;
}

// One CSV field (RFC 4180): quoted, its quotes doubled, when it holds a comma, a quote or
// a line end (issue 26: a scenario name with a comma shifted every column after it).
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string trials_csv(const std::vector<Cell>& cells) {
  std::string out =
      "case,config,trial,outcome,time_s,time_limit_s,fouls,corrections_used,first_choice,"
      "stuck_cause\n";
  for (const auto& c : cells) {
    for (const auto& t : c.trials) {
      out += fmt::format("{},{},{},{},{:.2f},{:.0f},{},{},{},{}\n", csv_field(c.scenario),
                         csv_field(c.mode), t.index + 1, csv_field(t.outcome), t.time_s,
                         t.time_limit_s, t.fouls, t.corrections_used, csv_field(t.first_choice),
                         csv_field(t.stuck_cause));
    }
  }
  return out;
}

}  // namespace cdemo::experiment
