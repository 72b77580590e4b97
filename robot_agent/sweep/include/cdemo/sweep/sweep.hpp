#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cdemo/sim/scenario.hpp"
#include "cdemo/sim/simulator.hpp"

// Plays the hand-coded robot (vision, FSM, selectors: what robot_agent --mode ha runs) over
// many layouts and says where it fails to reach a decision, times out or gets stuck.
namespace cdemo::sweep {

struct SweepConfig {
  int trials = 3;                  // per layout
  std::uint32_t first_trial = 0;   // trial indices (and seeds) of each layout start here
  double first_decision_s = 60.0;  // a trial must reach its first decision within this
  // Stop each trial at its first decision (or at first_decision_s): the quick check of
  // whether the robot always gets going. Otherwise trials run to their end.
  bool stop_at_first_decision = false;
  int jobs = 1;  // layouts played in parallel; the results do not depend on it

  void validate() const;  // throws std::invalid_argument naming the field
};

struct SweepTrial {
  std::uint32_t trial = 0;
  sim::Outcome outcome = sim::Outcome::kNone;  // kNone: stopped at its first decision
  double time_s = 0.0;
  double first_decision_s = -1.0;  // -1: none
  int decisions = 0;
  int kicks = 0;
  std::string stuck_cause;  // a timeout's cause
};

struct LayoutResult {
  sim::Scenario scenario;
  std::vector<SweepTrial> trials;

  [[nodiscard]] int without_first_decision(double within_s) const;
  [[nodiscard]] int timeouts() const;
  [[nodiscard]] int stuck() const;
  [[nodiscard]] int goals() const;
  // Worse first: more trials without a decision, then more stuck, timeouts, fewer goals.
  [[nodiscard]] double badness(double within_s) const;
};

// Called after each layout (for progress): layouts done, layouts in all.
using SweepProgress = std::function<void(std::size_t done, std::size_t total)>;

// Asked between FSM steps; true stops the sweep (layouts not played are left out).
using SweepStop = std::function<bool()>;

[[nodiscard]] std::vector<LayoutResult> play_layouts(const std::vector<sim::Scenario>& layouts,
                                                     const SweepConfig& config,
                                                     const SweepProgress& progress = {},
                                                     const SweepStop& stop = {});

struct SweepSummary {
  int layouts = 0;
  int trials = 0;
  int without_first_decision = 0;
  int timeouts = 0;
  int stuck = 0;
  int goals = 0;
  std::vector<std::pair<std::string, int>> causes;  // timeout cause (numbers dropped) -> count
};
[[nodiscard]] SweepSummary summarize(const std::vector<LayoutResult>& results, double within_s);

// The results worst first (LayoutResult::badness), ties in layout order.
[[nodiscard]] std::vector<const LayoutResult*> worst_first(const std::vector<LayoutResult>& results,
                                                           double within_s);

// A fixed-width report: the summary, the causes, and the worst layouts.
[[nodiscard]] std::string format_report(const std::vector<LayoutResult>& results,
                                        const SweepConfig& config, std::size_t worst);

}  // namespace cdemo::sweep
