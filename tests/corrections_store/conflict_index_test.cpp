// ConflictIndex against the brute-force definition: every stored correction of the
// same point with another choice whose Algorithm 3 similarity is above tau. The index
// prunes whole subtrees by a bound; these sets (random, tie-heavy, at the threshold,
// sorted, churned) check that the pruning never changes an answer.
#include "cdemo/store/conflict_index.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "cdemo/core/free_space.hpp"
#include "cdemo/core/similarity.hpp"

namespace cdemo::store {
namespace {

using core::Action;
using core::Choice;
using core::Correction;
using core::DecisionPoint;

// The index beside a plain map of what it should hold.
class Checked {
 public:
  Checked(const core::DecisionConfig& config, std::size_t leaf_rows)
      : config_(config), index_(config, leaf_rows), similarity_(config) {}

  void upsert(const Correction& c) {
    index_.upsert(c);
    live_[c.id] = c;
  }
  void erase(std::uint64_t id) { EXPECT_EQ(index_.erase(id), live_.erase(id) == 1); }
  [[nodiscard]] std::vector<std::uint64_t> brute(DecisionPoint point,
                                                 const core::ObservedState& state,
                                                 const Choice& choice,
                                                 std::uint64_t self_id) const {
    std::vector<std::uint64_t> out;
    for (const auto& [id, c] : live_) {
      if (c.point != point || c.choice == choice || id == self_id) continue;
      if (similarity_.similarity(state, c.state) > config_.tau) out.push_back(id);
    }
    return out;
  }
  // Checks one query; returns how many conflicts it has.
  std::size_t check(DecisionPoint point, const core::ObservedState& state, const Choice& choice,
                    std::uint64_t self_id = 0) {
    const auto expected = brute(point, state, choice, self_id);
    EXPECT_EQ(index_.conflicts(point, state, choice, self_id), expected);
    return expected.size();
  }
  [[nodiscard]] std::size_t size() const { return index_.size(); }
  [[nodiscard]] const std::map<std::uint64_t, Correction>& live() const { return live_; }

 private:
  core::DecisionConfig config_;
  ConflictIndex index_;
  core::StateSimilarity similarity_;
  std::map<std::uint64_t, Correction> live_;
};

// Goal bearings in front and behind, so both the aligned and the plain pairing and
// every goal-slot group are used.
core::ObservedState state_with(std::mt19937_64& rng, const core::DecisionConfig& config,
                               const std::vector<float>& values) {
  std::uniform_real_distribution<float> angle(-2.4F, 2.4F);
  auto s = core::make_open_state(config, angle(rng), 2.0F);
  std::uniform_int_distribution<std::size_t> pick(0, values.size() - 1);
  for (auto& d : s.slot_dist) d = values[pick(rng)];
  return s;
}

core::ObservedState uniform_state(std::mt19937_64& rng, const core::DecisionConfig& config) {
  std::uniform_real_distribution<float> angle(-2.4F, 2.4F);
  std::uniform_real_distribution<float> dist(0.0F, static_cast<float>(config.max_range_m));
  auto s = core::make_open_state(config, angle(rng), 2.0F);
  for (auto& d : s.slot_dist) d = dist(rng);
  return s;
}

Correction correction(std::uint64_t id, core::ObservedState state, std::mt19937_64& rng) {
  Correction c;
  c.id = id;
  c.point = rng() % 4 == 0 ? DecisionPoint::kDribbleDirection : DecisionPoint::kAction;
  c.state = std::move(state);
  c.choice = Choice{rng() % 2 == 0 ? Action::kShoot : Action::kDribble, -1};
  c.live = true;
  return c;
}

// A state close to `base`: each slot moved by up to `spread`, clamped to the range.
core::ObservedState near(const core::ObservedState& base, float spread, std::mt19937_64& rng,
                         const core::DecisionConfig& config) {
  auto s = base;
  std::uniform_real_distribution<float> jitter(-spread, spread);
  for (auto& d : s.slot_dist)
    d = std::clamp(d + jitter(rng), 0.0F, static_cast<float>(config.max_range_m));
  return s;
}

std::vector<core::DecisionConfig> configs() {
  std::vector<core::DecisionConfig> out;
  out.emplace_back();  // the defaults: 15 slots, K 5, tau 0.9, squared, goal twice
  core::DecisionConfig c;
  c.goal_slot_counting = core::GoalSlotCounting::kOnce;
  c.exponent = core::SimilarityExponent::kLinear;
  c.tau = 0.6;
  out.push_back(c);
  c = core::DecisionConfig{};
  c.slot_count = 5;
  c.k = 0.5;
  c.tau = 0.95;
  out.push_back(c);
  c = core::DecisionConfig{};
  c.slot_count = core::kMaxSlotCount;
  c.tau = 0.5;
  out.push_back(c);
  return out;
}

// Clusters of near states around a few centres: many conflicts, and leaves that have
// to split inside a cluster.
TEST(ConflictIndexTest, RandomClusteredSetsMatchTheBruteForceScan) {
  for (const auto& config : configs()) {
    for (const std::size_t leaf_rows : {2U, 7U, 64U}) {
      std::mt19937_64 rng(17 + leaf_rows + static_cast<unsigned>(config.slot_count));
      Checked checked(config, leaf_rows);
      std::vector<core::ObservedState> centres;
      for (int i = 0; i < 12; ++i) centres.push_back(uniform_state(rng, config));
      std::size_t found = 0;
      for (std::uint64_t id = 1; id <= 1500; ++id) {
        const auto& centre = centres[rng() % centres.size()];
        checked.upsert(correction(
            id, id % 5 == 0 ? uniform_state(rng, config) : near(centre, 0.2F, rng, config), rng));
        if (id % 50 == 0) {
          for (int q = 0; q < 10; ++q) {
            const auto query = near(centres[rng() % centres.size()], 0.2F, rng, config);
            found += checked.check(
                q % 3 == 0 ? DecisionPoint::kDribbleDirection : DecisionPoint::kAction, query,
                Choice{Action::kShoot, -1});
          }
        }
      }
      EXPECT_GT(found, 100U) << "the sets must hold conflicts, not only their absence";
    }
  }
}

// Distances from a handful of values, several of them the split points (halves and
// quarters of the range), on a few templates with up to two slots changed: exact
// duplicates, ties on every bound, and queries equal to stored states (similarity 1).
TEST(ConflictIndexTest, TieHeavySetsMatchTheBruteForceScan) {
  for (const auto& config : configs()) {
    for (const std::size_t leaf_rows : {2U, 5U, 32U}) {
      std::mt19937_64 rng(99 + leaf_rows);
      Checked checked(config, leaf_rows);
      const std::vector<float> values{0.0F, 1.0F, 2.0F, 2.0F, 3.0F, 4.0F, 0.05F};
      std::vector<core::ObservedState> templates;
      for (int i = 0; i < 20; ++i) templates.push_back(state_with(rng, config, values));
      std::size_t found = 0;
      for (std::uint64_t id = 1; id <= 1200; ++id) {
        auto s = templates[rng() % templates.size()];
        for (std::uint64_t k = rng() % 3; k > 0; --k)
          s.slot_dist[rng() % s.slot_dist.size()] = values[rng() % values.size()];
        checked.upsert(correction(id, s, rng));
      }
      for (const auto& [id, c] : checked.live()) {
        if (id % 7 != 0) continue;
        found += checked.check(c.point, c.state, Choice{Action::kDribble, 2}, id);
        found += checked.check(c.point, c.state, c.choice);
      }
      EXPECT_GT(found, 100U);
    }
  }
}

// All rows equal (a leaf that can never split), then one that differs.
TEST(ConflictIndexTest, IdenticalRowsStayInOneLeafAndAreAllFound) {
  const core::DecisionConfig config;
  std::mt19937_64 rng(5);
  Checked checked(config, 4);
  const auto base = uniform_state(rng, config);
  for (std::uint64_t id = 1; id <= 300; ++id) {
    auto c = correction(id, base, rng);
    c.point = DecisionPoint::kAction;
    checked.upsert(c);
  }
  EXPECT_GT(checked.check(DecisionPoint::kAction, base, Choice{Action::kShoot, -1}), 100U);
  auto other = base;
  other.slot_dist[3] = other.slot_dist[3] > 2.0F ? 0.0F : 4.0F;
  auto c = correction(301, other, rng);
  c.point = DecisionPoint::kAction;
  checked.upsert(c);
  checked.check(DecisionPoint::kAction, base, Choice{Action::kShoot, -1});
  checked.check(DecisionPoint::kAction, other, Choice{Action::kDribble, 1});
}

// Queries offset from stored states by about the largest mean difference that still
// conflicts, on both sides of it: the rows the bound has to keep are at its edge.
TEST(ConflictIndexTest, StatesAtTheThresholdMatchTheBruteForceScan) {
  const core::DecisionConfig config;  // tau 0.9, K 5: diff up to sqrt(ln(1/0.9)/5)
  const auto edge = static_cast<float>(std::sqrt(std::log(1.0 / config.tau) / config.k));
  std::mt19937_64 rng(23);
  Checked checked(config, 3);
  std::vector<core::ObservedState> stored;
  for (std::uint64_t id = 1; id <= 600; ++id) {
    auto s = uniform_state(rng, config);
    for (auto& d : s.slot_dist) d = std::clamp(d, 0.5F, 3.5F);
    auto c = correction(id, s, rng);
    c.point = DecisionPoint::kAction;
    checked.upsert(c);
    stored.push_back(s);
  }
  std::size_t found = 0;
  for (const float delta : {-2e-3F, -1e-5F, 0.0F, 1e-5F, 2e-3F}) {
    for (std::size_t i = 0; i < stored.size(); i += 5) {
      auto q = stored[i];
      for (auto& d : q.slot_dist) d += (rng() % 2 == 0 ? 1.0F : -1.0F) * (edge + delta);
      found += checked.check(DecisionPoint::kAction, q, Choice{Action::kDribble, 0});
    }
  }
  EXPECT_GT(found, 50U);
}

// Distances inserted in ascending order (a k-d tree split at medians would grow a
// chain), then churn: supersedes move rows, retracts remove them, ids are reused.
TEST(ConflictIndexTest, SortedInsertsAndChurnMatchTheBruteForceScan) {
  core::DecisionConfig config;
  config.slot_count = 6;
  std::mt19937_64 rng(31);
  Checked checked(config, 4);
  for (std::uint64_t id = 1; id <= 2000; ++id) {
    auto s = core::make_open_state(config, 0.2F, 2.0F);
    for (std::size_t k = 0; k < s.slot_dist.size(); ++k)
      s.slot_dist[k] = static_cast<float>(id) * 0.0019F * static_cast<float>(k % 2 + 1) * 0.5F;
    checked.upsert(correction(id, s, rng));
  }
  std::size_t found = 0;
  for (int round = 0; round < 3000; ++round) {
    const std::uint64_t id = 1 + rng() % 2000;
    if (round % 3 == 0) {
      checked.erase(id);
    } else {
      const auto it = checked.live().find(1 + rng() % 2000);
      auto s = it != checked.live().end() ? near(it->second.state, 0.05F, rng, config)
                                          : uniform_state(rng, config);
      checked.upsert(correction(id, s, rng));
    }
    if (round % 30 == 0) {
      const auto it = checked.live().lower_bound(1 + rng() % 2000);
      if (it == checked.live().end()) continue;
      found += checked.check(it->second.point, near(it->second.state, 0.05F, rng, config),
                             Choice{Action::kShoot, -1}, it->first);
    }
  }
  EXPECT_GT(found, 20U);
  EXPECT_EQ(checked.size(), checked.live().size());
}

}  // namespace
}  // namespace cdemo::store
