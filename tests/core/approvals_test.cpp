// Issue 25, beyond the paper: the approval veto (docs/algorithms.md, "Approvals as
// evidence"). Seen failing with the veto's comparison turned around (`>` for `<`).
#include "cdemo/core/approvals.hpp"

#include <gtest/gtest.h>

namespace cdemo::core {
namespace {

Correction make(std::uint64_t id, ObservedState state, Action action) {
  Correction c;
  c.id = id;
  c.point = DecisionPoint::kAction;
  c.state = std::move(state);
  c.choice = {action, -1};
  return c;
}

Correction approval(std::uint64_t id, ObservedState state, Action action) {
  Correction c = make(id, std::move(state), action);
  c.kind = CorrectionKind::kApproval;
  return c;
}

class ApprovalVetoTest : public ::testing::Test {
 protected:
  DecisionConfig config;
  CorrectiveDecider decider{config};
  CorrectionDatabase corrections{config};
  ApprovalDatabase approvals{config};
  ObservedState blocked() {
    auto s = make_open_state(config, 0.0F, 3.0F);
    s.slot_dist[7] = 1.0F;  // hand-coded: dribble
    return s;
  }
  ObservedState moved(float by) {
    auto s = blocked();
    s.slot_dist[3] -= by;
    return s;
  }
  Decision decide(const ObservedState& s) {
    return apply_approval_veto(decider.decide(DecisionPoint::kAction, s, &corrections), s,
                               &approvals);
  }
};

TEST_F(ApprovalVetoTest, ACorrectionFiresWhereItIsCloserThanEveryApproval) {
  ASSERT_TRUE(corrections.apply(make(1, blocked(), Action::kShoot)).ok());
  ASSERT_TRUE(approvals.apply(approval(1, moved(1.2F), Action::kDribble)).ok());
  const auto d = decide(moved(0.2F));
  EXPECT_EQ(d.source, DecisionSource::kCorrection);
  EXPECT_EQ(d.final_choice.action, Action::kShoot);
}

TEST_F(ApprovalVetoTest, AnApprovalAsCloseAsTheCorrectionKeepsTheHandCodedChoice) {
  ASSERT_TRUE(corrections.apply(make(1, blocked(), Action::kShoot)).ok());
  ASSERT_TRUE(approvals.apply(approval(1, moved(0.5F), Action::kDribble)).ok());
  const auto d = decide(moved(0.375F));  // 0.375 from the correction, 0.125 from the approval
  EXPECT_EQ(d.source, DecisionSource::kHandCoded);
  EXPECT_EQ(d.final_choice.action, Action::kDribble);
  EXPECT_NE(d.reason.find("approval veto"), std::string::npos) << d.reason;
  // A tie goes to the approval too (0.25 from each, exact in float).
  const auto tie = decide(moved(0.25F));
  EXPECT_EQ(tie.source, DecisionSource::kHandCoded);
}

TEST_F(ApprovalVetoTest, AnApprovalOfTheCorrectionsOwnChoiceDoesNotVeto) {
  ASSERT_TRUE(corrections.apply(make(1, blocked(), Action::kShoot)).ok());
  ASSERT_TRUE(approvals.apply(approval(1, moved(0.3F), Action::kShoot)).ok());
  EXPECT_EQ(decide(moved(0.3F)).source, DecisionSource::kCorrection);
}

// The rule is the nearest approval of another choice: a nearer approval that agrees
// with the correction does not hide it (seen failing with nearest_disagreeing scanning
// the correction's own bucket too).
TEST_F(ApprovalVetoTest, ANearerAgreeingApprovalDoesNotHideADisagreeingOne) {
  ASSERT_TRUE(corrections.apply(make(1, blocked(), Action::kShoot)).ok());
  ASSERT_TRUE(approvals.apply(approval(2, moved(0.3F), Action::kShoot)).ok());
  ASSERT_TRUE(approvals.apply(approval(3, moved(0.5F), Action::kDribble)).ok());
  const auto d = decide(moved(0.375F));  // 0.375 from the correction, 0.125 from approval 3
  EXPECT_EQ(d.source, DecisionSource::kHandCoded) << d.reason;
  EXPECT_NE(d.reason.find("approval 3"), std::string::npos) << d.reason;
}

// Approvals never count as corrections: each database keeps its own kind, and a mixed
// stream can be fed to both (seen failing with CorrectionDatabase::apply taking any kind).
TEST_F(ApprovalVetoTest, EachDatabaseKeepsItsOwnKind) {
  ASSERT_TRUE(corrections.apply(approval(1, blocked(), Action::kShoot)).ok());
  ASSERT_TRUE(approvals.apply(make(2, blocked(), Action::kShoot)).ok());
  EXPECT_EQ(corrections.size(), 0U);
  EXPECT_EQ(approvals.size(), 0U);
  EXPECT_EQ(decider.decide(DecisionPoint::kAction, blocked(), &corrections).source,
            DecisionSource::kHandCoded);
  ASSERT_TRUE(approvals.apply(approval(1, blocked(), Action::kShoot)).ok());
  EXPECT_EQ(approvals.size(DecisionPoint::kAction), 1U);
  // A retracted version removes it.
  auto retracted = approval(1, blocked(), Action::kShoot);
  retracted.live = false;
  ASSERT_TRUE(approvals.apply(retracted).ok());
  EXPECT_EQ(approvals.size(), 0U);
}

TEST_F(ApprovalVetoTest, DribbleApprovalsDisagreeBySlot) {
  auto direction = [&](std::uint64_t id, ObservedState s, int slot, CorrectionKind kind) {
    Correction c;
    c.id = id;
    c.point = DecisionPoint::kDribbleDirection;
    c.state = std::move(s);
    c.choice = {Action::kDribble, slot};
    c.kind = kind;
    return c;
  };
  ASSERT_TRUE(approvals.apply(direction(1, moved(0.1F), 4, CorrectionKind::kApproval)).ok());
  ASSERT_TRUE(approvals.apply(direction(2, moved(0.5F), 9, CorrectionKind::kApproval)).ok());
  EXPECT_EQ(approvals.size(DecisionPoint::kDribbleDirection), 2U);
  const auto other = approvals.nearest_disagreeing(DecisionPoint::kDribbleDirection, moved(0.1F),
                                                   Choice{Action::kDribble, 4});
  ASSERT_TRUE(other.has_value());
  EXPECT_EQ(other->correction_id, 2U);
  // The same id with another slot moves to that slot's index.
  ASSERT_TRUE(approvals.apply(direction(2, moved(0.5F), 4, CorrectionKind::kApproval)).ok());
  EXPECT_FALSE(approvals
                   .nearest_disagreeing(DecisionPoint::kDribbleDirection, moved(0.1F),
                                        Choice{Action::kDribble, 4})
                   .has_value());
  EXPECT_FALSE(
      approvals.apply(direction(3, moved(0.5F), config.slot_count, CorrectionKind::kApproval))
          .ok());
}

TEST_F(ApprovalVetoTest, NoApprovalsOrNoCorrectionLeaveTheDecisionAsItIs) {
  const auto plain = decide(blocked());
  EXPECT_EQ(plain.source, DecisionSource::kHandCoded);
  ASSERT_TRUE(corrections.apply(make(1, blocked(), Action::kShoot)).ok());
  const auto d = decider.decide(DecisionPoint::kAction, blocked(), &corrections);
  EXPECT_EQ(apply_approval_veto(d, blocked(), nullptr).source, DecisionSource::kCorrection);
}

}  // namespace
}  // namespace cdemo::core
