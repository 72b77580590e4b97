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

class ApprovalVetoTest : public ::testing::Test {
 protected:
  DecisionConfig config;
  CorrectiveDecider decider{config};
  CorrectionDatabase corrections{config};
  CorrectionDatabase approvals{config};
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
  ASSERT_TRUE(approvals.apply(make(1, moved(1.2F), Action::kDribble)).ok());
  const auto d = decide(moved(0.2F));
  EXPECT_EQ(d.source, DecisionSource::kCorrection);
  EXPECT_EQ(d.final_choice.action, Action::kShoot);
}

TEST_F(ApprovalVetoTest, AnApprovalAsCloseAsTheCorrectionKeepsTheHandCodedChoice) {
  ASSERT_TRUE(corrections.apply(make(1, blocked(), Action::kShoot)).ok());
  ASSERT_TRUE(approvals.apply(make(1, moved(0.5F), Action::kDribble)).ok());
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
  ASSERT_TRUE(approvals.apply(make(1, moved(0.3F), Action::kShoot)).ok());
  EXPECT_EQ(decide(moved(0.3F)).source, DecisionSource::kCorrection);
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
