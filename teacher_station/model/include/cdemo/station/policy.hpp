#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cdemo/station/views.hpp"

namespace cdemo::station {

// A scripted teacher for the headless station: it answers each request, and the
// answer goes over DDS exactly like a person's.
class Policy {
 public:
  virtual ~Policy() = default;
  // `truth` is the simulator's ground truth for this request when one arrived, else
  // null. nullopt: do not answer (the robot will go on after its deadline).
  [[nodiscard]] virtual std::optional<Answer> answer(const RequestView& request,
                                                     const TruthView* truth) = 0;
  // Whether answer() wants the ground truth; the station then waits for it a while.
  [[nodiscard]] virtual bool wants_truth() const { return false; }
  [[nodiscard]] virtual std::string name() const = 0;
  // Why the last answer was given, for the log ("" when there is nothing to add).
  [[nodiscard]] virtual std::string explain_last() const { return {}; }
};

// Approves every proposal: a demonstration session that stores nothing.
class ApproveAllPolicy : public Policy {
 public:
  [[nodiscard]] std::optional<Answer> answer(const RequestView& request,
                                             const TruthView* truth) override;
  [[nodiscard]] std::string name() const override { return "approve-all"; }
};

// Approves like ApproveAllPolicy, but only once the request's world truth has come (or
// its wait for it ran out): the oracle's answer path, through the station's queue and
// the truth matching, without the oracle's simulations. For the round-trip bench.
class ApproveAfterTruthPolicy : public ApproveAllPolicy {
 public:
  [[nodiscard]] bool wants_truth() const override { return true; }
  [[nodiscard]] std::string name() const override { return "approve-after-truth"; }
};

// Revises every proposal: the other action, or the offered slot farthest from the
// proposed one (ties to the freer slot). For tests that need corrections.
class ReviseAllPolicy : public Policy {
 public:
  [[nodiscard]] std::optional<Answer> answer(const RequestView& request,
                                             const TruthView* truth) override;
  [[nodiscard]] std::string name() const override { return "revise-all"; }
};

// Revises every `period`-th request (counting from 1) and approves the others.
class AlternatePolicy : public Policy {
 public:
  // Throws std::invalid_argument for period < 1.
  explicit AlternatePolicy(int period = 2);
  [[nodiscard]] std::optional<Answer> answer(const RequestView& request,
                                             const TruthView* truth) override;
  [[nodiscard]] std::string name() const override { return "alternate"; }

 private:
  int period_;
  long count_ = 0;
  ReviseAllPolicy revise_;
};

// Never answers: stands for a teacher who walked away.
class SilentPolicy : public Policy {
 public:
  [[nodiscard]] std::optional<Answer> answer(const RequestView& /*request*/,
                                             const TruthView* /*truth*/) override {
    return std::nullopt;
  }
  [[nodiscard]] std::string name() const override { return "silent"; }
};

// The revision ReviseAllPolicy gives, exposed for tests.
[[nodiscard]] Answer revise_answer(const RequestView& request);

// approve-all, approve-after-truth, revise-all, alternate, silent (the oracle is made
// by the app).
[[nodiscard]] std::vector<std::string> simple_policy_names();
[[nodiscard]] std::unique_ptr<Policy> make_simple_policy(const std::string& name);

}  // namespace cdemo::station
