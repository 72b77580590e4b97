#include "cdemo/agent/trial_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "cdemo/sim_backend/simulated_robot.hpp"
#include "cdemo/util/statistics.hpp"
#include "cdemo/vision/renderer.hpp"

namespace cdemo::agent {

TrialSummary summarize(const std::vector<TrialRecord>& records) {
  TrialSummary s;
  s.trials = static_cast<int>(records.size());
  std::vector<double> goal_times;
  for (const auto& r : records) {
    if (r.outcome == sim::Outcome::kGoal) goal_times.push_back(r.time_s);
  }
  s.goals = static_cast<int>(goal_times.size());
  for (const auto& r : records) s.stuck += is_stuck(r) ? 1 : 0;
  const auto stats = util::mean_and_std(goal_times);
  s.mean_s = stats.mean;
  s.std_s = stats.std;
  return s;
}

bool is_stuck(const TrialRecord& record) { return record.stuck_cause.rfind("stuck:", 0) == 0; }

struct TrialRunner::Impl {
  vision::CameraModel top_camera{vision::nao_top_camera()};
  vision::CameraModel bottom_camera{vision::nao_bottom_camera()};
  vision::Renderer top_renderer;
  vision::Renderer bottom_renderer;
  behavior::FreeSpacePerception perception;
  behavior::BallPerception ball;
  std::unique_ptr<sim::Simulator> simulator;

  explicit Impl(const RunnerConfig& config)
      : top_renderer(top_camera),
        bottom_renderer(bottom_camera),
        perception(top_camera, config.decision),
        ball(top_camera, bottom_camera) {}
};

TrialRunner::TrialRunner(sim::Scenario scenario, RunnerConfig config,
                         behavior::DecisionMaker& decisions)
    : scenario_(std::move(scenario)),
      config_(std::move(config)),
      decisions_(decisions),
      impl_(std::make_unique<Impl>(config_)) {
  config_.decision.validate();
  config_.sim.validate();
  config_.pose_noise.validate();
}

TrialRunner::~TrialRunner() = default;

const sim::WorldState* TrialRunner::current_world() const {
  return impl_->simulator ? &impl_->simulator->world() : nullptr;
}

int TrialRunner::current_fouls() const { return impl_->simulator ? impl_->simulator->fouls() : 0; }

TrialRecord TrialRunner::run_trial(std::uint32_t trial, const StepHook& on_step,
                                   const StopCheck& should_stop, double time_limit_s) {
  const auto wall_start = std::chrono::steady_clock::now();
  TrialRecord record;
  record.trial = trial;
  record.seed = sim::trial_seed(scenario_.seed, trial);
  current_seed_ = record.seed;
  current_trial_ = trial;
  current_time_limit_s_ =
      time_limit_s > 0.0 ? std::min(time_limit_s, scenario_.time_limit_s) : scenario_.time_limit_s;
  record.time_limit_s = current_time_limit_s_;
  impl_->simulator = std::make_unique<sim::Simulator>(sim::initial_world(scenario_), config_.sim,
                                                      record.seed, current_time_limit_s_);
  // The pose estimate's noise has its own stream, so it does not shift the world's draws.
  sim::PoseEstimator estimator(config_.pose_noise, record.seed ^ 0x9E3779B97F4A7C15ULL);
  sim_backend::SimulatedRobot robot(*impl_->simulator, impl_->top_renderer, impl_->bottom_renderer,
                                    estimator);

  behavior::FsmConfig fsm_config;
  fsm_config.robot_id = config_.robot_id;
  fsm_config.slot_count = config_.decision.slot_count;
  fsm_config.request_nonce = config_.request_nonce;
  fsm_config.first_request = next_request_;
  behavior::DribblingFsm fsm(robot.hardware(), decisions_, impl_->perception, impl_->ball,
                             fsm_config);
  fsm.reset(trial);
  while (fsm.state() != behavior::FsmState::kFinished) {
    if (should_stop && should_stop()) break;
    fsm.step();
    if (on_step) on_step(fsm, impl_->simulator->world());
  }

  next_request_ = fsm.next_request();
  const auto& sim = *impl_->simulator;
  record.outcome = sim.outcome();
  record.time_s = sim.world().time_s;
  record.fouls = sim.fouls();
  record.kicks = sim.kicks();
  record.missed_contacts = sim.missed_contacts();
  record.frames = robot.frames_rendered();
  record.trajectory = sim.trajectory();
  if (record.outcome == sim::Outcome::kTimeout) {
    record.stuck_cause = fsm.stuck_monitor().timeout_cause(record.time_s);
  }
  record.decision_log = fsm.decisions();
  if (!fsm.decisions().empty()) {
    const auto& first = fsm.decisions().front().decision;
    // An action decision that dribbles is followed by its direction decision.
    const bool dribbles = first.final_choice.action == core::Action::kDribble;
    if (!dribbles) {
      record.first_choice = "shoot";
    } else if (fsm.decisions().size() > 1) {
      record.first_choice = "slot " + std::to_string(fsm.decisions()[1].decision.final_choice.slot);
    }
  }
  for (const auto& d : fsm.decisions()) {
    ++record.decisions;
    switch (d.decision.source) {
      case core::DecisionSource::kCorrection:
        ++record.corrections_used;
        break;
      case core::DecisionSource::kTeacher:
        ++record.teacher_answers;
        break;
      case core::DecisionSource::kDeadline:
        ++record.deadline_fallbacks;
        break;
      case core::DecisionSource::kHandCoded:
        break;
    }
  }
  decisions_.on_trial_end(trial);
  record.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return record;
}

}  // namespace cdemo::agent
