// Speed of the simulator parts the oracle teacher leans on: the ground-truth
// free space, whole hand-coded trials, and evaluate() for both decision points.
#include <benchmark/benchmark.h>

#include <stdexcept>
#include <string>

#include "cdemo/sim/ground_truth.hpp"
#include "cdemo/sim/policy.hpp"
#include "cdemo/sim/rollout.hpp"
#include "cdemo/sim/scenario.hpp"

namespace {

using cdemo::sim::Scenario;
using cdemo::sim::SimConfig;
using cdemo::sim::Simulator;
using cdemo::sim::WorldState;

Scenario load(const std::string& name) {
  const auto r =
      cdemo::sim::load_scenario(std::string(CDEMO_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
  if (!r.ok()) throw std::runtime_error(r.error().message);
  return r.value();
}

// The world at the first decision of case 1: the robot lined up behind the ball.
WorldState first_decision() {
  SimConfig c;
  c.noiseless = true;
  const Scenario s = load("case1");
  Simulator sim(cdemo::sim::initial_world(s), c, 1, s.time_limit_s);
  (void)cdemo::sim::prepare_decision(sim);
  return sim.world();
}

void BM_ObserveTruth(benchmark::State& state) {
  const WorldState truth = first_decision();
  const cdemo::core::DecisionConfig config;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cdemo::sim::observe_truth(truth, config, truth.attacker));
  }
}
BENCHMARK(BM_ObserveTruth)->Unit(benchmark::kMicrosecond);

void BM_HandCodedTrial(benchmark::State& state) {
  const Scenario s = load("case2");
  const cdemo::core::HandCodedSelectors selectors(cdemo::core::DecisionConfig{});
  SimConfig c;
  c.record_trajectory = false;
  std::uint32_t trial = 0;
  for (auto _ : state) {
    Simulator sim(cdemo::sim::initial_world(s), c, cdemo::sim::trial_seed(s.seed, trial++),
                  s.time_limit_s);
    cdemo::sim::play_hand_coded(sim, selectors, cdemo::sim::kDefaultRayStep);
    benchmark::DoNotOptimize(sim.world().time_s);
  }
}
BENCHMARK(BM_HandCodedTrial)->Unit(benchmark::kMicrosecond);

// One evaluate() call: 20 rollouts of one action.
void BM_EvaluateAction(benchmark::State& state) {
  const WorldState truth = first_decision();
  const cdemo::sim::ActionEvaluator evaluator{cdemo::sim::EvaluatorConfig{}};
  const cdemo::core::Choice shoot{cdemo::core::Action::kShoot, -1};
  std::uint64_t seed = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        evaluator.evaluate(truth, cdemo::core::DecisionPoint::kAction, shoot, seed++));
  }
}
BENCHMARK(BM_EvaluateAction)->Unit(benchmark::kMillisecond);

// A whole oracle answer at kAction: 2 actions x 20 rollouts.
void BM_BestAction(benchmark::State& state) {
  const WorldState truth = first_decision();
  const cdemo::sim::ActionEvaluator evaluator{cdemo::sim::EvaluatorConfig{}};
  const auto candidates = evaluator.all_candidates(cdemo::core::DecisionPoint::kAction);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        evaluator.best_choice(truth, cdemo::core::DecisionPoint::kAction, candidates, seed++));
  }
}
BENCHMARK(BM_BestAction)->Unit(benchmark::kMillisecond);

// A whole oracle answer at kDribbleDirection: 15 slots x 10 rollouts.
void BM_BestDirection(benchmark::State& state) {
  const WorldState truth = first_decision();
  const cdemo::sim::ActionEvaluator evaluator{cdemo::sim::EvaluatorConfig{}};
  const auto candidates = evaluator.all_candidates(cdemo::core::DecisionPoint::kDribbleDirection);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(evaluator.best_choice(
        truth, cdemo::core::DecisionPoint::kDribbleDirection, candidates, seed++));
  }
}
BENCHMARK(BM_BestDirection)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
