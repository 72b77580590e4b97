#include "cdemo/robot_model/validate.hpp"

#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "cdemo/agent/trial_runner.hpp"
#include "cdemo/robot_model/robot_rollout.hpp"
#include "cdemo/util/statistics.hpp"

namespace cdemo::robot_model {
namespace {

using Clock = std::chrono::steady_clock;

// A fresh decision maker per trial: the policy's forcing is per trial.
std::unique_ptr<behavior::DecisionMaker> policy_maker(const core::DecisionConfig& decision,
                                                      int first_slot) {
  if (first_slot < 0) return std::make_unique<behavior::HandCodedDecisionMaker>(decision);
  return std::make_unique<ForcedFirstChoice>(decision, nullptr,
                                             core::DecisionPoint::kDribbleDirection,
                                             core::Choice{core::Action::kDribble, first_slot});
}

void add_trial(PolicyRun& run, sim::Outcome outcome, double time_s, double limit_s, int fouls) {
  const bool goal = outcome == sim::Outcome::kGoal;
  run.times.push_back(goal ? time_s : limit_s);
  run.goals += goal ? 1 : 0;
  run.fouls += fouls;
}

ValidationRow play_policy(const sim::Scenario& layout, const ValidationConfig& config,
                          int first_slot, const std::function<void()>& tick) {
  ValidationRow row;
  row.layout = layout.name;
  row.policy = first_slot < 0 ? "HA" : "slot " + std::to_string(first_slot) + " first";
  agent::RunnerConfig runner;
  runner.decision = config.decision;
  const RobotRolloutPlayer player(config.decision, PerceptionErrorModel::measured_defaults(),
                                  runner.pose_noise);
  for (int t = 0; t < config.trials; ++t) {
    const auto trial = config.first_trial + static_cast<std::uint32_t>(t);
    auto start = Clock::now();
    auto camera_maker = policy_maker(config.decision, first_slot);
    agent::TrialRunner runs(layout, runner, *camera_maker);
    const auto record = runs.run_trial(trial);
    add_trial(row.camera, record.outcome, record.time_s, record.time_limit_s, record.fouls);
    row.camera.wall_s += std::chrono::duration<double>(Clock::now() - start).count();

    start = Clock::now();
    const std::uint64_t seed = sim::trial_seed(layout.seed, trial);
    sim::Simulator sim(sim::initial_world(layout), runner.sim, seed, layout.time_limit_s);
    auto model_maker = policy_maker(config.decision, first_slot);
    const auto played = player.play_trial(sim, *model_maker, seed);
    add_trial(row.model, played.outcome, played.time_s, layout.time_limit_s, played.fouls);
    row.model.wall_s += std::chrono::duration<double>(Clock::now() - start).count();
    if (tick) tick();
  }
  return row;
}

std::string describe(const PolicyRun& run) {
  const auto m = util::mean_interval(run.times);
  const int n = static_cast<int>(run.times.size());
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "%.0f s [%.0f, %.0f], %d%% goals, %.2f fouls, %.1f ms",
                m.mean, m.low, m.high, n > 0 ? 100 * run.goals / n : 0,
                n > 0 ? static_cast<double>(run.fouls) / n : 0.0,
                n > 0 ? 1000.0 * run.wall_s / n : 0.0);
  return buffer;
}

}  // namespace

void ValidationConfig::validate() const {
  if (trials < 2) throw std::invalid_argument("ValidationConfig.trials: must be >= 2");
  const core::SlotFan fan(decision.slot_count);
  for (int s : first_slots) {
    if (s < 0 || s >= fan.count()) {
      throw std::invalid_argument("ValidationConfig.first_slots: slot " + std::to_string(s) +
                                  " is outside the fan of " + std::to_string(fan.count()));
    }
  }
  decision.validate();
}

std::vector<ValidationRow> validate_model(const std::vector<sim::Scenario>& layouts,
                                          const ValidationConfig& config,
                                          const std::function<void(int, int)>& progress) {
  config.validate();
  std::vector<int> policies = {-1};
  policies.insert(policies.end(), config.first_slots.begin(), config.first_slots.end());
  const int total = static_cast<int>(layouts.size() * policies.size()) * config.trials;
  int done = 0;
  std::vector<ValidationRow> rows;
  for (const auto& layout : layouts) {
    for (int slot : policies) {
      rows.push_back(play_policy(layout, config, slot, [&] {
        if (progress && ++done % 25 == 0) progress(done, total);
      }));
    }
  }
  return rows;
}

std::string format_validation(const std::vector<ValidationRow>& rows) {
  std::string out =
      "| layout | policy | cameras (time, fail = limit; goals; fouls/trial; wall per trial) | "
      "perception model | model - cameras |\n|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    const auto d = util::welch_difference(r.model.times, r.camera.times);
    char diff[64];
    std::snprintf(diff, sizeof diff, "%+.0f s [%+.0f, %+.0f]", d.mean, d.low, d.high);
    out += "| " + r.layout + " | " + r.policy + " | " + describe(r.camera) + " | " +
           describe(r.model) + " | " + diff + " |\n";
  }
  return out;
}

}  // namespace cdemo::robot_model
