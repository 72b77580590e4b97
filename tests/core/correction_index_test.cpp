#include "cdemo/core/correction_index.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "cdemo/core/similarity.hpp"

namespace cdemo::core {
namespace {

ObservedState random_state(std::mt19937_64& rng, const DecisionConfig& config) {
  std::uniform_real_distribution<float> dist(0.0F, static_cast<float>(config.max_range_m));
  std::uniform_real_distribution<float> angle(-3.1F, 3.1F);
  ObservedState s = make_open_state(config, angle(rng), 1.0F + dist(rng));
  for (auto& d : s.slot_dist) d = dist(rng);
  return s;
}

Correction make(std::uint64_t id, DecisionPoint point, ObservedState state, Choice choice) {
  Correction c;
  c.id = id;
  c.point = point;
  c.state = std::move(state);
  c.choice = choice;
  return c;
}

TEST(CorrectionIndex, EmptyIndexHasNoMatch) {
  DecisionConfig config;
  CorrectionIndex index(DecisionPoint::kAction, config);
  EXPECT_FALSE(index.best_match(make_open_state(config, 0.0F, 3.0F)).has_value());
}

TEST(CorrectionIndex, MatchesTheReferenceImplementationOnRandomStates) {
  DecisionConfig config;
  std::mt19937_64 rng(1234);
  CorrectionIndex index(DecisionPoint::kAction, config);
  std::vector<Correction> stored;
  for (std::uint64_t id = 1; id <= 3000; ++id) {
    stored.push_back(make(id, DecisionPoint::kAction, random_state(rng, config),
                          Choice{id % 2 ? Action::kShoot : Action::kDribble, -1}));
    ASSERT_TRUE(index.upsert(stored.back()).ok());
  }
  StateSimilarity reference(config);
  for (int q = 0; q < 200; ++q) {
    const auto current = random_state(rng, config);
    double best = -1;
    std::uint64_t best_id = 0;
    for (const auto& c : stored) {
      const double s = reference.similarity(current, c.state);
      if (s > best) {
        best = s;
        best_id = c.id;
      }
    }
    const auto match = index.best_match(current);
    ASSERT_TRUE(match.has_value());
    // The index sums the reference's float terms in the same order: exactly equal.
    EXPECT_EQ(match->similarity, best) << "query " << q;
    EXPECT_EQ(match->correction_id, best_id) << "query " << q;
  }
}

// Every change is in the very next lookup (the layout is updated in place, not
// rebuilt later), whatever the order of ids: interleaved adds in shuffled id order,
// supersessions that move a row to another goal slot, and removals, each checked
// against a brute-force scan of what is stored at that moment.
TEST(CorrectionIndex, EveryChangeIsInTheNextLookupInAnyOrder) {
  DecisionConfig config;
  std::mt19937_64 rng(99);
  CorrectionIndex index(DecisionPoint::kAction, config);
  std::map<std::uint64_t, Correction> stored;
  std::vector<std::uint64_t> ids(600);
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = i + 1;
  std::shuffle(ids.begin(), ids.end(), rng);
  const StateSimilarity reference(config);
  auto check = [&](const ObservedState& current, int step) {
    double best = -1;
    std::uint64_t best_id = 0;
    for (const auto& [id, c] : stored) {
      const double s = reference.similarity(current, c.state);
      if (s > best) {
        best = s;
        best_id = id;
      }
    }
    const auto match = index.best_match(current);
    ASSERT_EQ(match.has_value(), !stored.empty()) << "step " << step;
    if (!match) return;
    EXPECT_EQ(match->correction_id, best_id) << "step " << step;
    EXPECT_EQ(match->similarity, best) << "step " << step;
  };
  for (std::size_t step = 0; step < ids.size(); ++step) {
    auto c = make(ids[step], DecisionPoint::kAction, random_state(rng, config),
                  Choice{Action::kShoot, -1});
    ASSERT_TRUE(index.upsert(c).ok());
    stored[c.id] = c;
    check(c.state, static_cast<int>(step));  // the new row itself must win (similarity 1)
    if (step % 3 == 0) {                     // supersede a random stored one with a new state
      auto it = std::next(stored.begin(), static_cast<long>(rng() % stored.size()));
      it->second.state = random_state(rng, config);
      ASSERT_TRUE(index.upsert(it->second).ok());
      check(it->second.state, static_cast<int>(step));
    }
    if (step % 5 == 4) {  // remove a random one
      auto it = std::next(stored.begin(), static_cast<long>(rng() % stored.size()));
      EXPECT_TRUE(index.erase(it->first));
      stored.erase(it);
    }
    check(random_state(rng, config), static_cast<int>(step));
  }
  EXPECT_EQ(index.size(), stored.size());
}

// Issue 16: the first lookup after an insert into a 100k set sees the insert.
TEST(CorrectionIndex, TheFirstLookupAfterAnInsertIntoALargeSetSeesIt) {
  DecisionConfig config;
  std::mt19937_64 rng(5);
  CorrectionIndex index(DecisionPoint::kAction, config);
  for (std::uint64_t id = 1; id <= 100000; ++id) {
    ASSERT_TRUE(index
                    .upsert(make(id, DecisionPoint::kAction, random_state(rng, config),
                                 Choice{Action::kDribble, -1}))
                    .ok());
  }
  const auto query = random_state(rng, config);
  const auto before = index.best_match(query);
  ASSERT_TRUE(before.has_value());
  EXPECT_LT(before->similarity, 1.0);
  ASSERT_TRUE(
      index.upsert(make(100001, DecisionPoint::kAction, query, Choice{Action::kShoot, -1})).ok());
  const auto after = index.best_match(query);
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->correction_id, 100001U);
  EXPECT_EQ(after->similarity, 1.0);
  EXPECT_EQ(after->choice.action, Action::kShoot);
  EXPECT_TRUE(index.erase(100001));
  EXPECT_EQ(index.best_match(query)->correction_id, before->correction_id);
}

TEST(CorrectionIndex, TiesGoToTheSmallestId) {
  DecisionConfig config;
  CorrectionIndex index(DecisionPoint::kAction, config);
  const auto state = make_open_state(config, 0.2F, 3.0F);
  ASSERT_TRUE(index.upsert(make(9, DecisionPoint::kAction, state, {Action::kShoot, -1})).ok());
  ASSERT_TRUE(index.upsert(make(4, DecisionPoint::kAction, state, {Action::kDribble, -1})).ok());
  ASSERT_TRUE(index.upsert(make(6, DecisionPoint::kAction, state, {Action::kShoot, -1})).ok());
  const auto match = index.best_match(state);
  ASSERT_TRUE(match);
  EXPECT_EQ(match->correction_id, 4U);
  EXPECT_EQ(match->choice.action, Action::kDribble);
  EXPECT_DOUBLE_EQ(match->similarity, 1.0);
}

TEST(CorrectionIndex, TiesAcrossGoalSlotGroupsGoToTheSmallestId) {
  DecisionConfig config;
  CorrectionIndex index(DecisionPoint::kAction, config);
  // Two stored states with different goal slots but identical after alignment.
  auto a = make_open_state(config, 0.0F, 3.0F);   // goal slot 7
  auto b = make_open_state(config, 0.25F, 3.0F);  // goal slot 8
  ASSERT_TRUE(index.upsert(make(20, DecisionPoint::kAction, a, {})).ok());
  ASSERT_TRUE(index.upsert(make(10, DecisionPoint::kAction, b, {})).ok());
  const auto match = index.best_match(a);
  ASSERT_TRUE(match);
  EXPECT_EQ(match->correction_id, 10U);
}

TEST(CorrectionIndex, UpsertReplacesAndEraseRemoves) {
  DecisionConfig config;
  CorrectionIndex index(DecisionPoint::kDribbleDirection, config);
  auto state = make_open_state(config, 0.0F, 3.0F);
  ASSERT_TRUE(
      index.upsert(make(1, DecisionPoint::kDribbleDirection, state, {Action::kDribble, 3})).ok());
  ASSERT_TRUE(
      index.upsert(make(1, DecisionPoint::kDribbleDirection, state, {Action::kDribble, 5})).ok());
  EXPECT_EQ(index.size(), 1U);
  EXPECT_EQ(index.best_match(state)->choice.slot, 5);
  EXPECT_TRUE(index.erase(1));
  EXPECT_FALSE(index.erase(1));
  EXPECT_FALSE(index.best_match(state).has_value());
}

TEST(CorrectionIndex, RefusesBadCorrectionsAndKeepsWhatItHad) {
  DecisionConfig config;
  CorrectionIndex index(DecisionPoint::kDribbleDirection, config);
  auto state = make_open_state(config, 0.0F, 3.0F);
  ASSERT_TRUE(
      index.upsert(make(1, DecisionPoint::kDribbleDirection, state, {Action::kDribble, 3})).ok());
  auto wrong_point = index.upsert(make(2, DecisionPoint::kAction, state, {}));
  ASSERT_FALSE(wrong_point.ok());
  EXPECT_NE(wrong_point.error().message.find("decision point"), std::string::npos);
  auto bad_slot =
      index.upsert(make(1, DecisionPoint::kDribbleDirection, state, {Action::kDribble, 15}));
  ASSERT_FALSE(bad_slot.ok());
  EXPECT_NE(bad_slot.error().message.find("slot 15"), std::string::npos);
  auto bad_state = state;
  bad_state.slot_dist.pop_back();
  EXPECT_FALSE(
      index.upsert(make(1, DecisionPoint::kDribbleDirection, bad_state, {Action::kDribble, 2}))
          .ok());
  EXPECT_EQ(index.size(), 1U);
  EXPECT_EQ(index.best_match(state)->choice.slot, 3);
}

TEST(CorrectionIndex, CurrentGoalBehindUsesPlainComparisonOverAllGroups) {
  DecisionConfig config;
  CorrectionIndex index(DecisionPoint::kAction, config);
  StateSimilarity reference(config);
  std::mt19937_64 rng(7);
  for (std::uint64_t id = 1; id <= 200; ++id) {
    ASSERT_TRUE(index.upsert(make(id, DecisionPoint::kAction, random_state(rng, config), {})).ok());
  }
  auto current = random_state(rng, config);
  current.goal_angle = 2.9F;
  const auto match = index.best_match(current);
  ASSERT_TRUE(match);
  EXPECT_GT(match->similarity, 0.0);
}

}  // namespace
}  // namespace cdemo::core
