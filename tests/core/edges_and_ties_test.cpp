// Defects found by an independent re-implementation of Algorithms 1-3 (issue 10): the
// fan's edges at +-pi/2, ties between stored corrections, and Algorithm 2 at +-pi.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "cdemo/core/correction_index.hpp"
#include "cdemo/core/selectors.hpp"
#include "cdemo/core/similarity.hpp"

namespace cdemo::core {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr float kHalfPiF = std::numbers::pi_v<float> / 2.0F;

// The float states carry for a bearing computed in double.
float as_float(double bearing) { return static_cast<float>(bearing); }

// Floats from `steps` ulps below `centre` to `steps` ulps above it.
std::vector<float> ulps_around(float centre, int steps) {
  std::vector<float> out{centre};
  float down = centre;
  float up = centre;
  for (int i = 0; i < steps; ++i) {
    down = std::nextafter(down, -10.0F);
    up = std::nextafter(up, 10.0F);
    out.push_back(down);
    out.push_back(up);
  }
  return out;
}

Correction make(std::uint64_t id, const ObservedState& state) {
  Correction c;
  c.id = id;
  c.point = DecisionPoint::kAction;
  c.state = state;
  return c;
}

// The naive reference: Algorithm 3 against every stored state, the smallest diff
// winning and an equal diff going to the smallest id.
Match naive_best(const std::vector<Correction>& stored, const ObservedState& current,
                 const DecisionConfig& config) {
  const StateSimilarity similarity(config);
  double best_diff = std::numeric_limits<double>::infinity();
  std::uint64_t best_id = 0;
  for (const auto& c : stored) {
    const double diff = similarity.difference(current, c.state);
    if (diff < best_diff || (diff == best_diff && c.id < best_id)) {
      best_diff = diff;
      best_id = c.id;
    }
  }
  return Match{best_id, similarity.similarity_from_difference(best_diff), {}, -1};
}

class EdgeBearings : public ::testing::Test {
 protected:
  DecisionConfig config;
  SlotFan fan{15};
  HandCodedSelectors selectors{config};
};

// Algorithms 1, 2, 3, make_open_state and the index must all call a bearing "behind"
// or "in front" the same way, including the floats next to +-pi/2.
TEST_F(EdgeBearings, OneFrontBehindClassificationEverywhere) {
  std::vector<float> angles = ulps_around(kHalfPiF, 40);
  for (const float a : ulps_around(-kHalfPiF, 40)) angles.push_back(a);
  for (const float a : {0.0F, 1.2F, -1.2F, 1.6F, -1.6F, 3.0F, -3.0F}) angles.push_back(a);
  CorrectionIndex index(DecisionPoint::kAction, config);
  std::uint64_t id = 0;
  for (const float a : angles) {
    const auto state = make_open_state(config, a, 3.0F);
    const bool behind = goal_behind(a);
    const int slot = goal_slot(state, fan, GoalSlotRule::kContainsGoalCentre);
    EXPECT_EQ(slot < 0, behind) << a;
    EXPECT_EQ(fan.slot_of(a) < 0, behind) << a;
    EXPECT_EQ(goal_slot(state, fan, GoalSlotRule::kMiddleFlagged) < 0, behind) << a;
    // Open state, goal 3 m away: Algorithm 1 shoots exactly when the goal is in front.
    EXPECT_EQ(selectors.select_action(state), behind ? Action::kDribble : Action::kShoot) << a;
    index.clear();
    ASSERT_TRUE(index.upsert(make(++id, state)).ok());
    EXPECT_EQ(index.best_match(state)->stored_goal_slot, slot) << a;
    // Only bearings clearly past the edge (not float or double rounding of it) are behind.
    const double off_edge = std::abs(static_cast<double>(a)) - kPi / 2.0;
    if (off_edge <= 1e-7) {
      EXPECT_FALSE(behind) << a;
    }
    if (off_edge >= 1e-5) {
      EXPECT_TRUE(behind) << a;
    }
  }
}

TEST_F(EdgeBearings, RightAngleMapsToTheEdgeSlot) {
  for (const float a : {as_float(kPi / 2.0), kHalfPiF, std::nextafter(kHalfPiF, 0.0F),
                        std::nextafter(kHalfPiF, 2.0F), 1.5707F}) {
    const auto left = make_open_state(config, a, 3.0F);
    EXPECT_EQ(goal_slot(left, fan, GoalSlotRule::kContainsGoalCentre), 14) << a;
    EXPECT_EQ(left.goal_flags[14], 1) << a;  // make_open_state flags it
    EXPECT_EQ(goal_slot(left, fan, GoalSlotRule::kMiddleFlagged), 14) << a;
    const auto right = make_open_state(config, -a, 3.0F);
    EXPECT_EQ(goal_slot(right, fan, GoalSlotRule::kContainsGoalCentre), 0) << -a;
    EXPECT_EQ(right.goal_flags[0], 1) << -a;
    EXPECT_EQ(goal_slot(right, fan, GoalSlotRule::kMiddleFlagged), 0) << -a;
  }
  EXPECT_EQ(fan.slot_of(kPi / 2.0), 14);
  EXPECT_EQ(fan.slot_of(static_cast<double>(kHalfPiF)), 14);
  EXPECT_EQ(fan.slot_of(-kPi / 2.0 - 1e-9), 0);
  EXPECT_EQ(fan.slot_of(-static_cast<double>(kHalfPiF)), 0);
  // middle_flagged at the edges, with flags of a goal wider than one slot.
  auto state = make_open_state(config, kHalfPiF, 3.0F);
  state.goal_flags.assign(15, 0);
  state.goal_flags[13] = state.goal_flags[14] = 1;
  EXPECT_EQ(goal_slot(state, fan, GoalSlotRule::kMiddleFlagged), 13);  // the lower of two
  state.goal_angle = -kHalfPiF;
  state.goal_flags.assign(15, 0);
  state.goal_flags[0] = 1;
  EXPECT_EQ(goal_slot(state, fan, GoalSlotRule::kMiddleFlagged), 0);
  // A goal centre behind is behind under either rule, even if an edge slot touches it.
  state.goal_angle = -1.7F;
  EXPECT_EQ(goal_slot(state, fan, GoalSlotRule::kMiddleFlagged), -1);
}

// The reported case: a goal at exactly pi/2 got no goal slot, so a state that matches
// perfectly after alignment scored 1.3e-11 instead of 1.0 (as it does at 1.5707).
TEST_F(EdgeBearings, SimilarityAlignsOnTheEdgeSlot) {
  auto stored = make_open_state(config, -kHalfPiF, 3.0F);  // goal slot 0
  stored.slot_dist[0] = 1.0F;
  const StateSimilarity similarity(config);
  for (const float a : {as_float(kPi / 2.0), 1.5707F}) {
    auto current = make_open_state(config, a, 3.0F);  // goal slot 14
    for (auto& d : current.slot_dist) d = 0.0F;
    current.slot_dist[14] = 1.0F;  // only slot 14 meets stored slot 0 after alignment
    EXPECT_DOUBLE_EQ(similarity.similarity(current, stored), 1.0) << a;
    CorrectionIndex index(DecisionPoint::kAction, config);
    ASSERT_TRUE(index.upsert(make(1, stored)).ok());
    EXPECT_DOUBLE_EQ(index.best_match(current)->similarity, 1.0) << a;
  }
}

// docs/algorithms.md, decided in issue 26: a correction taught with the goal behind is
// reused with the goal in front at full similarity when the distances are equal (no
// goal slot to align on, so slot by slot; Algorithm 3 has no bearing term), by the
// reference and the index alike.
TEST_F(EdgeBearings, AGoalBehindCorrectionMatchesAGoalInFrontStateWithTheSameDistances) {
  auto stored = make_open_state(config, 2.5F, 3.0F);   // goal behind
  auto current = make_open_state(config, 0.2F, 3.0F);  // goal in front
  for (std::size_t i = 0; i < stored.slot_dist.size(); ++i) {
    stored.slot_dist[i] = current.slot_dist[i] = 0.5F + 0.1F * static_cast<float>(i);
  }
  const StateSimilarity similarity(config);
  EXPECT_DOUBLE_EQ(similarity.similarity(current, stored), 1.0);
  CorrectionIndex index(DecisionPoint::kAction, config);
  ASSERT_TRUE(index.upsert(make(1, stored)).ok());
  EXPECT_DOUBLE_EQ(index.best_match(current)->similarity, 1.0);
}

// States travel as float (DDS) or as shortest/9-digit float text (JSON): the goal
// slot of an edge bearing must survive both, and match the slot of the double bearing.
TEST_F(EdgeBearings, FloatRoundTripKeepsTheEdgeSlot) {
  for (const double bearing : {kPi / 2.0, -kPi / 2.0, 1.5707963, -1.5707963, 1.5707964}) {
    const float f = as_float(bearing);
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, f).ptr;
    float shortest = 0.0F;
    std::from_chars(text, end, shortest);
    std::snprintf(text, sizeof text, "%.9g", static_cast<double>(f));
    const float nine_digits = as_float(std::strtod(text, nullptr));
    const int expected = bearing > 0 ? 14 : 0;
    EXPECT_EQ(fan.slot_of(bearing), expected) << bearing;
    for (const float g : {f, shortest, nine_digits}) {
      EXPECT_EQ(g, f) << bearing;
      EXPECT_EQ(fan.slot_of(static_cast<double>(g)), expected) << bearing;
      const auto state = make_open_state(config, g, 3.0F);
      EXPECT_EQ(goal_slot(state, fan, GoalSlotRule::kContainsGoalCentre), expected) << bearing;
    }
  }
}

class Ties : public ::testing::Test {
 protected:
  DecisionConfig config;
};

// Identical distances, so every stored row has diff 0 whatever its goal slot: the
// smallest id must win with the current goal behind, in front, and at an edge.
TEST_F(Ties, EveryBranchGoesToTheSmallestId) {
  CorrectionIndex index(DecisionPoint::kAction, config);
  std::vector<Correction> stored;
  // The smallest id is in a goal-slot group, the goal-behind group comes first in
  // the layout and holds larger ids.
  const std::vector<std::pair<std::uint64_t, float>> rows = {
      {5, 2.5F}, {3, -2.0F}, {1, 0.5F}, {2, -1.2F}, {4, kHalfPiF}};
  for (const auto& [id, angle] : rows) {
    stored.push_back(make(id, make_open_state(config, angle, 3.0F)));
    ASSERT_TRUE(index.upsert(stored.back()).ok());
  }
  for (const float current_angle : {2.8F, -2.8F, 0.0F, kHalfPiF, -kHalfPiF, 3.1F}) {
    const auto current = make_open_state(config, current_angle, 3.0F);
    const auto match = index.best_match(current);
    ASSERT_TRUE(match);
    EXPECT_EQ(match->correction_id, 1U) << "current goal at " << current_angle;
    EXPECT_EQ(naive_best(stored, current, config).correction_id, 1U) << current_angle;
  }
}

// Many exact ties: a few distance patterns on multiples of 0.5 m (exact in float and
// double), each stored under several ids with random goal bearings.
std::vector<Correction> tie_database(std::mt19937_64& rng, const DecisionConfig& config) {
  std::uniform_int_distribution<int> half_metres(0, 8);
  std::uniform_real_distribution<float> angle(-3.1F, 3.1F);
  std::vector<std::vector<float>> patterns(6, std::vector<float>(15));
  for (auto& p : patterns) {
    for (auto& d : p) d = 0.5F * static_cast<float>(half_metres(rng));
  }
  std::vector<std::uint64_t> ids(600);
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = 1000 + 7 * i;
  std::shuffle(ids.begin(), ids.end(), rng);
  std::vector<Correction> stored;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    auto state = make_open_state(config, angle(rng), 3.0F);
    state.slot_dist = patterns[i % patterns.size()];
    stored.push_back(make(ids[i], state));
  }
  return stored;
}

TEST_F(Ties, IndexAgreesExactlyWithTheNaiveReferenceOnRandomTies) {
  for (const auto counting : {GoalSlotCounting::kTwice, GoalSlotCounting::kOnce}) {
    config.goal_slot_counting = counting;
    std::mt19937_64 rng(2024);
    const auto stored = tie_database(rng, config);
    CorrectionIndex index(DecisionPoint::kAction, config);
    for (const auto& c : stored) ASSERT_TRUE(index.upsert(c).ok());
    std::uniform_int_distribution<std::size_t> pick(0, stored.size() - 1);
    std::uniform_real_distribution<float> angle(-3.1F, 3.1F);
    int behind_queries = 0;
    for (int q = 0; q < 300; ++q) {
      auto current = stored[pick(rng)].state;
      current.goal_angle = angle(rng);
      behind_queries += goal_behind(current.goal_angle) ? 1 : 0;
      const auto match = index.best_match(current);
      const Match expected = naive_best(stored, current, config);
      ASSERT_TRUE(match);
      EXPECT_EQ(match->correction_id, expected.correction_id) << "query " << q;
      EXPECT_EQ(match->similarity, expected.similarity) << "query " << q;
    }
    EXPECT_GT(behind_queries, 50);
  }
}

// Not only on ties: the index computes the very diff the reference computes (the same
// float terms summed in the same order), so both pick the same id and similarity.
TEST_F(Ties, IndexAgreesExactlyWithTheReferenceOnRandomStates) {
  for (const auto rule : {GoalSlotRule::kContainsGoalCentre, GoalSlotRule::kMiddleFlagged}) {
    config.goal_slot_rule = rule;
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<float> dist(0.0F, 4.0F);
    std::uniform_real_distribution<float> angle(-3.1F, 3.1F);
    auto random_state = [&] {
      auto s = make_open_state(config, angle(rng), 3.0F);
      for (auto& d : s.slot_dist) d = dist(rng);
      return s;
    };
    std::vector<Correction> stored;
    CorrectionIndex index(DecisionPoint::kAction, config);
    for (std::uint64_t id = 1; id <= 2000; ++id) {
      stored.push_back(make(id, random_state()));
      ASSERT_TRUE(index.upsert(stored.back()).ok());
    }
    for (int q = 0; q < 200; ++q) {
      const auto current = random_state();
      const auto match = index.best_match(current);
      const Match expected = naive_best(stored, current, config);
      ASSERT_TRUE(match);
      EXPECT_EQ(match->correction_id, expected.correction_id) << "query " << q;
      EXPECT_EQ(match->similarity, expected.similarity) << "query " << q;
    }
  }
}

class DribbleBehind : public ::testing::Test {
 protected:
  DecisionConfig config;
  SlotFan fan{15};
  HandCodedSelectors selectors{config};
  int slot_for(float goal_angle) {
    return selectors.select_dribble_slot(make_open_state(config, goal_angle, 3.0F));
  }
};

// -pi and +pi are one direction, equally far from both edge centres: the printed `<`
// sends the tie to slot N-1, whichever sign the bearing carries.
TEST_F(DribbleBehind, PlusAndMinusPiTieToTheLastSlot) {
  const float pi_f = std::numbers::pi_v<float>;
  for (const float a : {as_float(kPi), as_float(-kPi), pi_f, -pi_f, std::nextafter(pi_f, 4.0F),
                        std::nextafter(-pi_f, -4.0F)}) {
    EXPECT_EQ(slot_for(a), 14) << a;
  }
  // Just off the tie the goal is on one side.
  EXPECT_EQ(slot_for(std::nextafter(pi_f, 0.0F)), 14);
  EXPECT_EQ(slot_for(std::nextafter(-pi_f, 0.0F)), 0);
}

// Away from the tie, the chosen edge slot is the one whose centre is nearer in
// angular distance (computed here in long double, wrapped to [0, pi]).
TEST_F(DribbleBehind, NearerEdgeCentreByAngularDistance) {
  auto angular = [](long double a, long double b) {
    long double d = std::fmod(std::fabs(a - b), 2.0L * std::numbers::pi_v<long double>);
    return std::min(d, 2.0L * std::numbers::pi_v<long double> - d);
  };
  for (float a = 1.58F; a < 3.14F; a += 0.01F) {
    for (const float g : {a, -a}) {
      const long double to_first = angular(fan.centre(0), g);
      const long double to_last = angular(fan.centre(14), g);
      EXPECT_EQ(slot_for(g), to_first < to_last ? 0 : 14) << g;
    }
  }
  EXPECT_EQ(slot_for(as_float(-kPi)), 14);  // and the tie, as above
}

}  // namespace
}  // namespace cdemo::core
