#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cdemo/core/approvals.hpp"
#include "cdemo/core/reuse.hpp"

namespace cdemo::behavior {

// What the FSM knows when it reaches a decision point.
struct DecisionContext {
  core::DecisionPoint point = core::DecisionPoint::kAction;
  core::ObservedState state;       // validated
  std::vector<int> offered_slots;  // slots the robot offers at kDribbleDirection
  std::uint32_t robot_id = 0;
  // Unique per robot process and decision: run nonce in the high bits, a counter
  // below. Used as the DDS request id, and as the key of the simulator's
  // WorldTruth for this decision.
  std::uint64_t request_id = 0;
  std::uint32_t trial = 0;
  double sim_time_s = 0.0;
};

// The one interface both decision points go through. The hand-coded selectors, the
// correction database and a remote teacher all answer through it, so the FSM never
// changes with the mode. decide() may block (a teacher) but must return by the
// implementation's own deadline.
class DecisionMaker {
 public:
  virtual ~DecisionMaker() = default;
  [[nodiscard]] virtual core::Decision decide(const DecisionContext& context) = 0;
  // Called once per trial end, e.g. to flush logs; default does nothing.
  virtual void on_trial_end(std::uint32_t /*trial*/) {}
  // Called when the kick that carried out this trial's latest decisions fouled (the
  // referee put the ball back); default does nothing.
  virtual void on_foul(std::uint32_t /*trial*/) {}
};

// Mode "ha": Algorithms 1 and 2 only.
class HandCodedDecisionMaker : public DecisionMaker {
 public:
  explicit HandCodedDecisionMaker(const core::DecisionConfig& config) : decider_(config) {}
  [[nodiscard]] core::Decision decide(const DecisionContext& context) override {
    return decider_.decide(context.point, context.state, nullptr);
  }

 private:
  core::CorrectiveDecider decider_;
};

// Mode "ha+cd": the reuse rule over a correction lookup (local or following the store),
// with the config's ReuseRule (foul memory) applied within each trial.
class CorrectedDecisionMaker : public DecisionMaker {
 public:
  // `approvals` (may be null): the teacher's approvals, for the approval veto
  // (core/approvals.hpp; beyond the paper, robot_agent --approvals).
  CorrectedDecisionMaker(const core::DecisionConfig& config,
                         std::shared_ptr<const core::CorrectionLookup> corrections,
                         std::shared_ptr<const core::ApprovalLookup> approvals = nullptr)
      : decider_(config), corrections_(std::move(corrections)), approvals_(std::move(approvals)) {}
  [[nodiscard]] core::Decision decide(const DecisionContext& context) override {
    if (context.trial != trial_) {
      trial_ = context.trial;
      memory_.begin_trial();
    }
    const bool remember = decider_.config().reuse.foul_memory;
    auto decision =
        core::apply_approval_veto(decider_.decide(context.point, context.state, corrections_.get(),
                                                  remember ? &memory_.withheld() : nullptr),
                                  context.state, approvals_.get());
    if (remember) memory_.note(decision);
    return decision;
  }
  void on_trial_end(std::uint32_t /*trial*/) override { memory_.begin_trial(); }
  void on_foul(std::uint32_t /*trial*/) override { memory_.on_foul(); }
  // A decision taken for this trial elsewhere (a teacher's rollout forcing its first
  // choice), remembered as if this maker had taken it.
  void note(const core::Decision& decision) {
    if (decider_.config().reuse.foul_memory) memory_.note(decision);
  }

 private:
  core::CorrectiveDecider decider_;
  std::shared_ptr<const core::CorrectionLookup> corrections_;
  std::shared_ptr<const core::ApprovalLookup> approvals_;
  core::TrialMemory memory_;
  std::uint32_t trial_ = 0;
};

}  // namespace cdemo::behavior
