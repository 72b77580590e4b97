#include "cdemo/experiment/tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "cdemo/util/progress.hpp"
#include "cdemo/util/statistics.hpp"

namespace cdemo::experiment {
namespace {

// Two-sided 95% quantile of Student's t for small samples, the normal value beyond.
double t_quantile_95(int degrees) {
  static const double table[] = {0,     12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365,
                                 2.306, 2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
                                 2.120, 2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069,
                                 2.064, 2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (degrees <= 0) return NAN;
  if (degrees <= 30) return table[degrees];
  if (degrees <= 60) return 2.000;
  if (degrees <= 120) return 1.980;
  return 1.960;
}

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

std::vector<std::string> scenarios_of(const std::vector<Cell>& cells) {
  std::vector<std::string> out;
  for (const auto& c : cells) {
    if (std::find(out.begin(), out.end(), c.scenario) == out.end()) out.push_back(c.scenario);
  }
  return out;
}

const Cell* find(const std::vector<Cell>& cells, const std::string& scenario,
                 const std::string& mode) {
  for (const auto& c : cells) {
    if (c.scenario == scenario && c.mode == mode) return &c;
  }
  return nullptr;
}

}  // namespace

CellStats cell_stats(const Cell& cell, std::size_t limit) {
  CellStats s;
  const std::size_t n = limit == 0 ? cell.trials.size() : std::min(limit, cell.trials.size());
  s.n = static_cast<int>(n);
  std::vector<double> goal_times;
  for (std::size_t i = 0; i < n; ++i) {
    if (cell.trials[i].outcome == "goal") goal_times.push_back(cell.trials[i].time_s);
  }
  s.goals = static_cast<int>(goal_times.size());
  if (s.n > 0) {
    const double p = static_cast<double>(s.goals) / s.n;
    s.success_rate = p;
    const double z = 1.96;
    const double denom = 1 + z * z / s.n;
    const double centre = (p + z * z / (2.0 * s.n)) / denom;
    const double half = z * std::sqrt(p * (1 - p) / s.n + z * z / (4.0 * s.n * s.n)) / denom;
    s.success_ci_low = centre - half;
    s.success_ci_high = centre + half;
  }
  if (s.goals == 0) return s;
  const auto stats = util::mean_and_std(goal_times);
  s.mean_s = stats.mean;
  s.std_s = stats.std;
  const double half = s.goals > 1 ? t_quantile_95(s.goals - 1) * s.std_s / std::sqrt(s.goals) : 0.0;
  s.ci_low_s = s.mean_s - half;
  s.ci_high_s = s.mean_s + half;
  return s;
}

Cell cell_from_results(const nlohmann::json& j) {
  Cell cell;
  for (const char* key : {"scenario", "mode", "trials"}) {
    if (!j.contains(key)) throw std::runtime_error(std::string("results: missing '") + key + "'");
  }
  cell.scenario = j["scenario"].get<std::string>();
  cell.mode = j["mode"].get<std::string>();
  for (const auto& t : j["trials"]) {
    Trial trial;
    trial.index = t.at("trial").get<int>();
    trial.outcome = t.at("outcome").get<std::string>();
    trial.time_s = t.at("time_s").get<double>();
    trial.fouls = t.at("fouls").get<int>();
    trial.corrections_used = t.at("corrections_used").get<int>();
    cell.trials.push_back(trial);
  }
  return cell;
}

std::string format_table_one(const std::vector<Cell>& cells, std::size_t rows) {
  const auto scenarios = scenarios_of(cells);
  const std::vector<std::string> modes{"ha", "ha+cd"};
  constexpr int kWidth = 19;
  std::string out = "TABLE I. Elapsed times during trials (m:ss; f = fouls)\n";
  out += fmt::format("{:<6}", "");
  for (const auto& s : scenarios) out += fmt::format("{:^{}}", s, 2 * kWidth);
  out += fmt::format("\n{:<6}", "Trial");
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    out += fmt::format("{:<{}}{:<{}}", "HA", kWidth, "HA+CD", kWidth);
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
            text = util::format_minutes(std::string(row) == "mean" ? st.mean_s : st.std_s);
          }
        }
        out += fmt::format("{:<{}}", text, kWidth);
      }
    }
    out += "\n";
  }
  return out;
}

std::string format_intervals(const std::vector<Cell>& cells) {
  std::string out = fmt::format("{:<8}{:<7}{:>6}  {:<26}{:<24}{}\n", "case", "mode", "n",
                                "mean goal time [95% CI]", "success [95% CI]", "verdict");
  for (const auto& s : scenarios_of(cells)) {
    const Cell* ha = find(cells, s, "ha");
    const Cell* cd = find(cells, s, "ha+cd");
    for (const Cell* c : {ha, cd}) {
      if (c == nullptr) continue;
      const auto st = cell_stats(*c);
      std::string verdict;
      if (c == cd && ha != nullptr) {
        const auto h = cell_stats(*ha);
        if (st.goals < 2 || h.goals < 2) {
          verdict = "too few goals to compare";
        } else if (st.ci_high_s < h.ci_low_s) {
          verdict = fmt::format("faster by {:.0f} s, intervals apart", h.mean_s - st.mean_s);
        } else if (st.mean_s < h.mean_s) {
          verdict = fmt::format("faster by {:.0f} s, intervals overlap", h.mean_s - st.mean_s);
        } else {
          verdict = fmt::format("NOT faster ({:+.0f} s)", st.mean_s - h.mean_s);
        }
      }
      out += fmt::format(
          "{:<8}{:<7}{:>6}  {:<26}{:<24}{}\n", s, c->mode, st.n,
          fmt::format("{} [{}, {}]", util::format_minutes(st.mean_s),
                      util::format_minutes(st.ci_low_s), util::format_minutes(st.ci_high_s)),
          fmt::format("{:.0f}% [{:.0f}, {:.0f}]", 100 * st.success_rate, 100 * st.success_ci_low,
                      100 * st.success_ci_high),
          verdict);
    }
  }
  return out;
}

std::string trials_csv(const std::vector<Cell>& cells) {
  std::string out = "case,mode,trial,outcome,time_s,fouls,corrections_used\n";
  for (const auto& c : cells) {
    for (const auto& t : c.trials) {
      out += fmt::format("{},{},{},{},{:.2f},{},{}\n", c.scenario, c.mode, t.index + 1, t.outcome,
                         t.time_s, t.fouls, t.corrections_used);
    }
  }
  return out;
}

}  // namespace cdemo::experiment
