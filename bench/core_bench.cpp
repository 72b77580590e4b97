// Lookup speed of the reuse rule: best match over 100,000 stored corrections with
// Algorithm 3 exactly as specified (goal-slot alignment, goal slot counted twice).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <random>
#include <vector>

#include "cdemo/core/approvals.hpp"
#include "cdemo/core/correction_index.hpp"
#include "cdemo/core/reuse.hpp"
#include "cdemo/core/similarity.hpp"
#include "cdemo/util/statistics.hpp"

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
    benchmark::DoNotOptimize(index.best_match(queries[0]));  // warms the caches
  }
};

using Clock = std::chrono::steady_clock;

// Reads every float once, eight lanes at a time with four independent sums (so the
// adds do not wait on each other): the memory-bound floor of a scan. Cloned for AVX2,
// as the index's own kernel is.
typedef float Floats8 __attribute__((vector_size(32)));
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
float sum_floats(const std::vector<float>& values) {
  Floats8 acc[4] = {};
  std::size_t i = 0;
  for (; i + 32 <= values.size(); i += 32) {
    for (int k = 0; k < 4; ++k) {
      Floats8 v;
      std::memcpy(&v, values.data() + i + 8 * k, sizeof(v));
      acc[k] += v;
    }
  }
  float sum = 0.0F;
  for (const auto& a : acc) {
    for (int lane = 0; lane < 8; ++lane) sum += a[lane];
  }
  for (; i < values.size(); ++i) sum += values[i];
  return sum;
}

using cdemo::util::percentile;

// Per-lookup latency, steady and right after an insert, beside the floor: one pass
// that reads every stored float once (the lookup cannot read less). Reports p50,
// p99 and max of single lookups, not of repetition means, and the ratios.
void BM_LookupLatencyAndFloor100k(benchmark::State& state) {
  static Fixture fixture(100000);
  auto& index = fixture.index;
  // The floor: the same 100k x 15 floats, summed in one pass from a flat array.
  std::vector<float> flat;
  flat.reserve(fixture.stored.size() * 15);
  for (const auto& c : fixture.stored)
    flat.insert(flat.end(), c.state.slot_dist.begin(), c.state.slot_dist.end());
  std::vector<double> steady_us;
  std::vector<double> after_insert_us;
  std::vector<double> floor_us;
  std::mt19937_64 rng(7);
  std::uint64_t next_id = fixture.stored.size() + 1;
  std::size_t q = 0;
  for (auto _ : state) {
    const auto& query = fixture.queries[q++ % fixture.queries.size()];
    auto t0 = Clock::now();
    benchmark::DoNotOptimize(index.best_match(query));
    auto t1 = Clock::now();
    steady_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    // A new correction, then the first lookup after it.
    cdemo::core::Correction c;
    c.id = next_id++;
    c.state = random_state(rng, fixture.config, true);
    if (!index.upsert(c).ok()) std::abort();
    t0 = Clock::now();
    benchmark::DoNotOptimize(index.best_match(query));
    t1 = Clock::now();
    after_insert_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    (void)index.erase(c.id);  // keep the set at 100k
    t0 = Clock::now();
    benchmark::DoNotOptimize(sum_floats(flat));
    t1 = Clock::now();
    floor_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  const double floor_p50 = percentile(floor_us, 0.5);
  state.counters["steady_p50_us"] = percentile(steady_us, 0.5);
  state.counters["steady_p99_us"] = percentile(steady_us, 0.99);
  state.counters["steady_max_us"] = percentile(steady_us, 1.0);
  state.counters["after_insert_p50_us"] = percentile(after_insert_us, 0.5);
  state.counters["after_insert_p99_us"] = percentile(after_insert_us, 0.99);
  state.counters["after_insert_max_us"] = percentile(after_insert_us, 1.0);
  state.counters["floor_read_p50_us"] = floor_p50;
  state.counters["ratio_steady_to_floor"] = percentile(steady_us, 0.5) / floor_p50;
  state.counters["ratio_after_insert_to_steady"] =
      percentile(after_insert_us, 0.5) / percentile(steady_us, 0.5);
}
BENCHMARK(BM_LookupLatencyAndFloor100k)->Unit(benchmark::kMicrosecond)->Iterations(400);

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

// The corrected decision with the approval veto (issue 25) against its floor, the plain
// lookup over the same N corrections, each decision timed on its own in the same loop.
// Worst case for the veto: every query is a stored correction's state nudged by 1 cm
// per slot, so the paper's rule replays a correction every time and the veto always
// makes its second lookup, over the approvals of the other action (half of M).
// Reports p50/p90/p99 of both and the ratio of the medians; docs/algorithms.md,
// "Approvals in the store", states the allowed ratio (<= 2 with M = N).
void BM_ApprovalVetoAgainstPlainLookup(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto m = static_cast<std::size_t>(state.range(1));
  const DecisionConfig config;
  cdemo::core::CorrectionDatabase corrections(config);
  cdemo::core::ApprovalDatabase approvals(config);
  std::mt19937_64 rng(42);
  std::vector<ObservedState> stored;
  for (std::size_t i = 0; i < n + m; ++i) {
    cdemo::core::Correction c;
    c.id = i + 1;
    c.state = random_state(rng, config, i % 10 != 0);
    c.choice.action = i % 2 == 0 ? cdemo::core::Action::kDribble : cdemo::core::Action::kShoot;
    c.kind =
        i < n ? cdemo::core::CorrectionKind::kCorrection : cdemo::core::CorrectionKind::kApproval;
    if (!(i < n ? corrections.apply(c) : approvals.apply(c)).ok()) std::abort();
    if (i < n) stored.push_back(c.state);
  }
  std::vector<ObservedState> queries;
  for (int q = 0; q < 64; ++q) {
    ObservedState s = stored[static_cast<std::size_t>(q) * 7919 % stored.size()];
    for (auto& d : s.slot_dist) d = std::max(0.0F, d - 0.01F);
    queries.push_back(std::move(s));
  }
  const cdemo::core::CorrectiveDecider decider(config);
  std::vector<double> plain_us;
  std::vector<double> veto_us;
  std::size_t replayed = 0;
  std::size_t vetoed = 0;
  std::size_t q = 0;
  for (auto _ : state) {
    const auto& query = queries[q++ % queries.size()];
    auto t0 = Clock::now();
    benchmark::DoNotOptimize(corrections.best_match(DecisionPoint::kAction, query));
    auto t1 = Clock::now();
    plain_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    t0 = Clock::now();
    const auto decision = cdemo::core::apply_approval_veto(
        decider.decide(DecisionPoint::kAction, query, &corrections), query, &approvals);
    t1 = Clock::now();
    benchmark::DoNotOptimize(decision);
    veto_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    replayed += decision.best_match && decision.best_match->similarity > config.tau ? 1 : 0;
    vetoed += decision.reason.find("approval veto") != std::string::npos ? 1 : 0;
  }
  const double plain_p50 = percentile(plain_us, 0.5);
  state.counters["plain_p50_us"] = plain_p50;
  state.counters["plain_p90_us"] = percentile(plain_us, 0.9);
  state.counters["plain_p99_us"] = percentile(plain_us, 0.99);
  state.counters["veto_p50_us"] = percentile(veto_us, 0.5);
  state.counters["veto_p90_us"] = percentile(veto_us, 0.9);
  state.counters["veto_p99_us"] = percentile(veto_us, 0.99);
  state.counters["ratio_veto_to_plain"] = percentile(veto_us, 0.5) / plain_p50;
  state.counters["replayed_share"] =
      static_cast<double>(replayed) / static_cast<double>(plain_us.size());
  state.counters["vetoed_share"] =
      static_cast<double>(vetoed) / static_cast<double>(plain_us.size());
}
BENCHMARK(BM_ApprovalVetoAgainstPlainLookup)
    ->Args({100000, 100000})
    ->Args({100000, 10000})
    ->Args({1000, 1000})
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(400);

}  // namespace

BENCHMARK_MAIN();
