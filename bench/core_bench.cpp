// Lookup speed of the reuse rule: best match over 100,000 stored corrections with
// Algorithm 3 exactly as specified (goal-slot alignment, goal slot counted twice).
#include <benchmark/benchmark.h>

#include <random>

#include "cdemo/core/correction_index.hpp"
#include "cdemo/core/similarity.hpp"

namespace {

using cdemo::core::CorrectionIndex;
using cdemo::core::DecisionConfig;
using cdemo::core::DecisionPoint;
using cdemo::core::ObservedState;

ObservedState random_state(std::mt19937_64& rng, const DecisionConfig& config, bool goal_in_front) {
  std::uniform_real_distribution<float> dist(0.0F, static_cast<float>(config.max_range_m));
  std::uniform_real_distribution<float> front(-1.5F, 1.5F);
  std::uniform_real_distribution<float> behind(1.7F, 3.1F);
  ObservedState s =
      cdemo::core::make_open_state(config, goal_in_front ? front(rng) : behind(rng), 3.0F);
  for (auto& d : s.slot_dist) d = dist(rng);
  return s;
}

struct Fixture {
  DecisionConfig config;
  CorrectionIndex index{DecisionPoint::kAction, config};
  std::vector<ObservedState> queries;
  std::vector<cdemo::core::Correction> stored;

  explicit Fixture(std::size_t n) {
    std::mt19937_64 rng(42);
    for (std::size_t i = 0; i < n; ++i) {
      cdemo::core::Correction c;
      c.id = i + 1;
      c.state = random_state(rng, config, i % 10 != 0);  // 10% with the goal behind
      if (!index.upsert(c).ok()) std::abort();
      stored.push_back(std::move(c));
    }
    for (int q = 0; q < 64; ++q) queries.push_back(random_state(rng, config, q % 8 != 0));
    benchmark::DoNotOptimize(index.best_match(queries[0]));  // builds the scan layout
  }
};

void BM_BestMatch100k(benchmark::State& state) {
  static Fixture fixture(100000);
  std::size_t q = 0;
  for (auto _ : state) {
    auto match = fixture.index.best_match(fixture.queries[q++ % fixture.queries.size()]);
    benchmark::DoNotOptimize(match);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 100000);
}
BENCHMARK(BM_BestMatch100k)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(15)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("p90", [](const std::vector<double>& v) {
      auto copy = v;
      std::sort(copy.begin(), copy.end());
      return copy[static_cast<std::size_t>(0.9 * (copy.size() - 1))];
    });

// The plain pairwise reference, for scale (the naive scalar scan).
void BM_NaiveScan100k(benchmark::State& state) {
  static Fixture fixture(100000);
  const cdemo::core::StateSimilarity similarity(fixture.config);
  std::size_t q = 0;
  for (auto _ : state) {
    const auto& query = fixture.queries[q++ % fixture.queries.size()];
    double best = -1.0;
    for (const auto& c : fixture.stored)
      best = std::max(best, similarity.similarity(query, c.state));
    benchmark::DoNotOptimize(best);
  }
}
BENCHMARK(BM_NaiveScan100k)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_BestMatch1k(benchmark::State& state) {
  static Fixture fixture(1000);
  std::size_t q = 0;
  for (auto _ : state) {
    auto match = fixture.index.best_match(fixture.queries[q++ % fixture.queries.size()]);
    benchmark::DoNotOptimize(match);
  }
}
BENCHMARK(BM_BestMatch1k)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
