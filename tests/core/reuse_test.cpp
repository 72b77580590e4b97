#include "cdemo/core/reuse.hpp"

#include <gtest/gtest.h>

namespace cdemo::core {
namespace {

Correction make(std::uint64_t id, DecisionPoint point, ObservedState state, Choice choice) {
  Correction c;
  c.id = id;
  c.point = point;
  c.state = std::move(state);
  c.choice = choice;
  return c;
}

class ReuseTest : public ::testing::Test {
 protected:
  DecisionConfig config;
  CorrectiveDecider decider{config};
  CorrectionDatabase db{config};
  ObservedState blocked() {
    auto s = make_open_state(config, 0.0F, 3.0F);
    s.slot_dist[7] = 1.0F;  // hand-coded: dribble
    return s;
  }
};

TEST_F(ReuseTest, EmptyDatabaseKeepsTheHandCodedChoice) {
  const auto d = decider.decide(DecisionPoint::kAction, blocked(), &db);
  EXPECT_EQ(d.source, DecisionSource::kHandCoded);
  EXPECT_EQ(d.final_choice.action, Action::kDribble);
  EXPECT_FALSE(d.best_match.has_value());
  const auto none = decider.decide(DecisionPoint::kAction, blocked(), nullptr);
  EXPECT_EQ(none.final_choice, d.final_choice);
}

TEST_F(ReuseTest, SimilarCorrectionReplacesTheHandCodedChoice) {
  ASSERT_TRUE(db.apply(make(1, DecisionPoint::kAction, blocked(), {Action::kShoot, -1})).ok());
  auto nearby = blocked();
  nearby.slot_dist[3] -= 0.3F;  // diff = 0.3/16: similarity ~0.998
  const auto d = decider.decide(DecisionPoint::kAction, nearby, &db);
  EXPECT_EQ(d.source, DecisionSource::kCorrection);
  EXPECT_EQ(d.hand_coded.action, Action::kDribble);
  EXPECT_EQ(d.final_choice.action, Action::kShoot);
  ASSERT_TRUE(d.best_match);
  EXPECT_EQ(d.best_match->correction_id, 1U);
  EXPECT_NE(d.reason.find("> tau"), std::string::npos);
}

TEST_F(ReuseTest, DissimilarCorrectionIsNotApplied) {
  ASSERT_TRUE(db.apply(make(1, DecisionPoint::kAction, blocked(), {Action::kShoot, -1})).ok());
  auto far = blocked();
  for (auto& d : far.slot_dist) d = 1.0F;  // diff ~ 2.8: similarity ~ 0
  const auto d = decider.decide(DecisionPoint::kAction, far, &db);
  EXPECT_EQ(d.source, DecisionSource::kHandCoded);
  ASSERT_TRUE(d.best_match);
  EXPECT_LT(d.best_match->similarity, config.tau);
  EXPECT_NE(d.reason.find("<= tau"), std::string::npos);
}

TEST_F(ReuseTest, SimilarityEqualToTauIsNotEnough) {
  DecisionConfig exact = config;
  exact.tau = 1.0;  // identical states have similarity exactly 1, not above it
  CorrectiveDecider strict(exact);
  CorrectionDatabase strict_db(exact);
  ASSERT_TRUE(
      strict_db.apply(make(1, DecisionPoint::kAction, blocked(), {Action::kShoot, -1})).ok());
  EXPECT_EQ(strict.decide(DecisionPoint::kAction, blocked(), &strict_db).source,
            DecisionSource::kHandCoded);
}

TEST_F(ReuseTest, CorrectionsOnlyAnswerTheirOwnDecisionPoint) {
  ASSERT_TRUE(
      db.apply(make(1, DecisionPoint::kDribbleDirection, blocked(), {Action::kDribble, 2})).ok());
  EXPECT_EQ(decider.decide(DecisionPoint::kAction, blocked(), &db).source,
            DecisionSource::kHandCoded);
  const auto d = decider.decide(DecisionPoint::kDribbleDirection, blocked(), &db);
  EXPECT_EQ(d.source, DecisionSource::kCorrection);
  EXPECT_EQ(d.final_choice.slot, 2);
}

TEST_F(ReuseTest, RetractedCorrectionIsRemoved) {
  auto c = make(1, DecisionPoint::kAction, blocked(), {Action::kShoot, -1});
  ASSERT_TRUE(db.apply(c).ok());
  c.live = false;
  ASSERT_TRUE(db.apply(c).ok());
  EXPECT_EQ(db.size(), 0U);
}

TEST_F(ReuseTest, GoalRelativeSlotReplayShiftsTheStoredSlot) {
  DecisionConfig relative = config;
  relative.slot_replay = SlotReplay::kGoalRelative;
  CorrectiveDecider decider_rel(relative);
  CorrectionDatabase db_rel(relative);
  auto stored = make_open_state(relative, 0.0F, 3.0F);  // goal slot 7
  ASSERT_TRUE(
      db_rel.apply(make(1, DecisionPoint::kDribbleDirection, stored, {Action::kDribble, 10})).ok());
  auto current = make_open_state(relative, 0.25F, 3.0F);  // goal slot 8
  const auto d = decider_rel.decide(DecisionPoint::kDribbleDirection, current, &db_rel);
  ASSERT_EQ(d.source, DecisionSource::kCorrection);
  EXPECT_EQ(d.final_choice.slot, 11);
  const auto absolute = decider.decide(DecisionPoint::kDribbleDirection, current, &db_rel);
  EXPECT_EQ(absolute.final_choice.slot, 10);
}

}  // namespace
}  // namespace cdemo::core

namespace cdemo::core {
namespace {

// Foul memory (ReuseRule::foul_memory): a correction whose kick fouled is withheld
// for the rest of the trial, and only that one.
TEST(TrialMemory, WithholdsTheCorrectionsOfAFoulingKickUntilTheTrialEnds) {
  DecisionConfig config;
  CorrectiveDecider decider{config};
  CorrectionDatabase db{config};
  auto state = make_open_state(config, 0.0F, 3.0F);
  state.slot_dist[7] = 1.0F;  // hand-coded: dribble
  Correction c;
  c.id = 4;
  c.point = DecisionPoint::kAction;
  c.state = state;
  c.choice = {Action::kShoot, -1};
  ASSERT_TRUE(db.apply(c).ok());

  TrialMemory memory;
  memory.begin_trial();
  auto first = decider.decide(DecisionPoint::kAction, state, &db, &memory.withheld());
  ASSERT_EQ(first.source, DecisionSource::kCorrection);
  memory.note(first);
  memory.on_foul();  // the shot touched a defender; the ball is put back
  ASSERT_EQ(memory.withheld(), std::vector<std::uint64_t>{4});

  const auto again = decider.decide(DecisionPoint::kAction, state, &db, &memory.withheld());
  EXPECT_EQ(again.source, DecisionSource::kHandCoded);
  EXPECT_EQ(again.final_choice.action, Action::kDribble);
  EXPECT_NE(again.reason.find("foul memory"), std::string::npos) << again.reason;
  // Without the memory (the paper's rule) the correction fires again.
  EXPECT_EQ(decider.decide(DecisionPoint::kAction, state, &db).source, DecisionSource::kCorrection);
  // A kick without a foul withholds nothing new, and a new trial forgets.
  memory.note(again);
  memory.on_foul();
  EXPECT_EQ(memory.withheld().size(), 1U);
  memory.begin_trial();
  EXPECT_TRUE(memory.withheld().empty());
}

}  // namespace
}  // namespace cdemo::core
