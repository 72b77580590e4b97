#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

// The experiment's results: per (case, mode) cells of trials as the robots report
// them (robot_agent --results JSON), Table I, and confidence intervals.
namespace cdemo::experiment {

struct Trial {
  int index = 0;
  std::string outcome;  // goal, out, own_goal, missed, timeout
  double time_s = 0.0;
  int fouls = 0;
  int corrections_used = 0;
};

struct Cell {
  std::string scenario;
  std::string mode;  // ha or ha+cd
  std::vector<Trial> trials;
};

struct CellStats {
  int n = 0;
  int goals = 0;
  double success_rate = 0.0;
  double mean_s = 0.0;  // over goals
  double std_s = 0.0;
  double ci_low_s = 0.0;  // 95% confidence interval of the mean goal time
  double ci_high_s = 0.0;
  double success_ci_low = 0.0;  // Wilson 95% interval of the success rate
  double success_ci_high = 0.0;
};

// Statistics over the first `limit` trials (all when limit is 0).
[[nodiscard]] CellStats cell_stats(const Cell& cell, std::size_t limit = 0);

// Parses a robot_agent --results file's JSON; throws std::runtime_error naming the
// missing field.
[[nodiscard]] Cell cell_from_results(const nlohmann::json& results);

// Table I: the first `rows` trials per case and mode as m:ss with outcome marks, then
// mean and std over the successful ones among them.
[[nodiscard]] std::string format_table_one(const std::vector<Cell>& cells, std::size_t rows);

// Per case and mode over all trials: mean goal time with its 95% interval, success
// rate, and whether HA+CD beats HA with intervals that do not overlap.
[[nodiscard]] std::string format_intervals(const std::vector<Cell>& cells);

// One CSV row per trial.
[[nodiscard]] std::string trials_csv(const std::vector<Cell>& cells);

}  // namespace cdemo::experiment
