// The corrections store without DDS: what one durable commit costs on this disk,
// next to the floors under it (a device flush, a plain SQLite commit), and the
// conflict scan that each new correction runs. Files live in $TMPDIR (default
// /tmp); put TMPDIR on the disk the store will use.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cdemo/core/free_space.hpp"
#include "cdemo/store/conflict_index.hpp"
#include "cdemo/store/store.hpp"
#include "store_floors.hpp"

namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const auto dir = fs::temp_directory_path() /
                   ("cdemo_store_engine_bench_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

cdemo::core::ObservedState random_state(std::mt19937_64& rng) {
  const cdemo::core::DecisionConfig config;
  std::uniform_real_distribution<float> distance(0.0F, 4.0F);
  auto state = cdemo::core::make_open_state(config, 0.3F, 2.0F);
  for (auto& d : state.slot_dist) d = distance(rng);
  return state;
}

using cdemo::bench::percentile;

// A page written and flushed, as a one-row WAL commit does: the floor of any durable
// acknowledgement on this disk (store_floors.hpp, shared with store_bench). range(0):
// idle microseconds before each flush. Back to back is the store under load; 5 ms apart
// is a teaching session, and on this VM a flush after idle time costs several times more.
void BM_DeviceFlush(benchmark::State& state) {
  const auto idle = std::chrono::microseconds(state.range(0));
  const auto dir = scratch("flush");
  std::vector<double> flush_us;
  for (auto _ : state) flush_us = cdemo::bench::flush_times_us(dir, 400, idle);
  state.counters["p50_us"] = percentile(flush_us, 0.50);
  state.counters["p99_us"] = percentile(flush_us, 0.99);
  fs::remove_all(dir);
}
BENCHMARK(BM_DeviceFlush)
    ->ArgName("idle_us")
    ->Arg(0)
    ->Arg(5000)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3);

// One-row transactions in WAL mode with synchronous=FULL: the "plain SQLite".
void BM_PlainSqliteCommit(benchmark::State& state) {
  const auto dir = scratch("sqlite");
  sqlite3* db = nullptr;
  if (sqlite3_open((dir / "plain.db").c_str(), &db) != SQLITE_OK) throw std::runtime_error("open");
  sqlite3_exec(db,
               "PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL;"
               "CREATE TABLE t(id INTEGER PRIMARY KEY, payload BLOB NOT NULL);",
               nullptr, nullptr, nullptr);
  sqlite3_stmt* insert = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO t(payload) VALUES(?1)", -1, &insert, nullptr);
  const std::vector<char> payload(120, 'x');
  for (auto _ : state) {
    sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    sqlite3_bind_blob(insert, 1, payload.data(), static_cast<int>(payload.size()), nullptr);
    sqlite3_step(insert);
    sqlite3_reset(insert);
    if (sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) {
      state.SkipWithError("commit failed");
      break;
    }
  }
  sqlite3_finalize(insert);
  sqlite3_close(db);
  fs::remove_all(dir);
}
BENCHMARK(BM_PlainSqliteCommit)->Unit(benchmark::kMicrosecond)->MinTime(1.0)->Repetitions(3);

// The floor of an engine commit of `range(0)` adds: plain SQLite inserting the same
// rows (a version row and a request row per addition) in transactions of that size,
// WAL, synchronous=FULL, in the same folder (store_floors.hpp).
void BM_PlainSqliteBatch(benchmark::State& state) {
  const auto batch = static_cast<std::size_t>(state.range(0));
  const auto dir = scratch("sqlite_batch");
  double per_s = 0.0;
  for (auto _ : state) per_s = cdemo::bench::sqlite_floor_per_s(dir / "floor.db", 20000, batch);
  state.counters["us_per_add"] = 1e6 / per_s;
  fs::remove_all(dir);
}
BENCHMARK(BM_PlainSqliteBatch)
    ->ArgName("batch")
    ->Arg(8)
    ->Arg(256)
    ->Iterations(1)
    ->Repetitions(3)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// CorrectionStore::commit of a batch of adds into a store that already holds
// `range(1)` corrections: SQLite, validation, idempotency and the conflict scan.
void BM_EngineCommit(benchmark::State& state) {
  const auto batch = static_cast<std::size_t>(state.range(0));
  const auto preloaded = static_cast<std::size_t>(state.range(1));
  const auto dir = scratch("engine");
  cdemo::store::StoreOptions options;
  options.db_path = (dir / "engine.db").string();
  auto opened = cdemo::store::CorrectionStore::open(options);
  if (!opened) throw std::runtime_error(opened.error().message);
  auto& store = *opened.value();
  std::mt19937_64 rng(11);
  std::uint64_t request_id = 1;
  auto make_batch = [&](std::size_t n) {
    std::vector<cdemo::store::ChangeRequest> requests(n);
    for (auto& r : requests) {
      r.client_id = 5;
      r.request_id = request_id++;
      r.point = cdemo::core::DecisionPoint::kAction;
      r.state = random_state(rng);
      r.choice = cdemo::bench::taught_choice(r.request_id);
      r.author_robot = 1;
      r.teacher = "bench";
    }
    return requests;
  };
  for (std::size_t done = 0; done < preloaded; done += 1000) {
    (void)store.commit(make_batch(std::min<std::size_t>(1000, preloaded - done)));
  }
  double committed_us = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto requests = make_batch(batch);
    state.ResumeTiming();
    const auto start = std::chrono::steady_clock::now();
    const auto outcomes = store.commit(requests);
    committed_us +=
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    if (outcomes.back().status != cdemo::store::ChangeOutcome::Status::kCommitted) {
      state.SkipWithError(outcomes.back().reason.c_str());
      break;
    }
  }
  state.counters["commits_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * static_cast<std::int64_t>(batch)),
                         benchmark::Counter::kIsRate);
  state.counters["us_per_add"] =
      committed_us / static_cast<double>(state.iterations() * static_cast<std::int64_t>(batch));
  opened.value().reset();
  fs::remove_all(dir);
}
BENCHMARK(BM_EngineCommit)
    ->ArgNames({"batch", "stored"})
    ->Args({1, 0})
    ->Args({1, 20000})
    ->Args({8, 20000})
    ->Args({256, 0})
    ->Args({256, 100000})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime()
    ->MinTime(1.0)
    ->Repetitions(3);

// Taught states are not uniform: a robot meets the same situations again. `clusters`
// centres, each state one of them moved by up to +-0.15 m per slot (0: uniform).
cdemo::core::ObservedState clustered_state(std::mt19937_64& rng,
                                           const std::vector<cdemo::core::ObservedState>& centres) {
  if (centres.empty()) return random_state(rng);
  std::uniform_real_distribution<float> jitter(-0.15F, 0.15F);
  auto state = centres[std::uniform_int_distribution<std::size_t>(0, centres.size() - 1)(rng)];
  for (auto& d : state.slot_dist) d = std::clamp(d + jitter(rng), 0.0F, 4.0F);
  return state;
}

// The conflict scan alone, over `range(0)` live corrections of one decision point,
// uniform (range(1) = 0) or around range(1) cluster centres. Reports the conflicts
// found per query, so a faster scan is seen giving the same answers.
void BM_ConflictScan(benchmark::State& state) {
  const cdemo::core::DecisionConfig config;
  cdemo::store::ConflictIndex index(config);
  std::mt19937_64 rng(3);
  std::vector<cdemo::core::ObservedState> centres;
  for (std::int64_t i = 0; i < state.range(1); ++i) centres.push_back(random_state(rng));
  for (std::int64_t i = 0; i < state.range(0); ++i) {
    cdemo::core::Correction c;
    c.id = static_cast<std::uint64_t>(i + 1);
    c.point = cdemo::core::DecisionPoint::kAction;
    c.state = clustered_state(rng, centres);
    c.choice = cdemo::core::Choice{
        i % 2 == 0 ? cdemo::core::Action::kShoot : cdemo::core::Action::kDribble, -1};
    c.live = true;
    index.upsert(c);
  }
  std::vector<cdemo::core::ObservedState> queries;
  for (int i = 0; i < 64; ++i) queries.push_back(clustered_state(rng, centres));
  std::size_t q = 0;
  double found = 0.0;
  for (auto _ : state) {
    const auto ids = index.conflicts(cdemo::core::DecisionPoint::kAction, queries[q],
                                     cdemo::core::Choice{cdemo::core::Action::kShoot, -1});
    found += static_cast<double>(ids.size());
    benchmark::DoNotOptimize(ids.data());
    q = (q + 1) % queries.size();
  }
  state.counters["conflicts"] =
      found / static_cast<double>(std::max<std::int64_t>(state.iterations(), 1));
}
BENCHMARK(BM_ConflictScan)
    ->ArgNames({"live", "clusters"})
    ->Args({1000, 0})
    ->Args({20000, 0})
    ->Args({100000, 0})
    ->Args({1000000, 0})
    ->Args({100000, 1000})
    ->Args({1000000, 1000})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
