#pragma once

#include <cstdint>
#include <memory>

#include "cdemo/sim/rollout.hpp"
#include "cdemo/sim/world_state.hpp"
#include "cdemo/station/policy.hpp"

namespace cdemo::station {

struct OracleConfig {
  int rollouts = 8;        // simulations per candidate
  std::uint64_t seed = 1;  // of the simulations; mixed with the request's identity
  // A teacher corrects clear mistakes only: revise when the best alternative is
  // expected to save at least this many seconds over the robot's proposal.
  double min_gain_s = 15.0;
  // And keeps to its earlier advice: a stored correction that matches above
  // `consistency_similarity` is preferred unless another choice beats it by min_gain_s.
  double consistency_similarity = 0.9;
  sim::EvaluatorConfig evaluator;

  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

// Stands in for the paper's human expert in simulated experiments: from the
// simulator's ground truth (WorldTruth, as from a motion-capture system, never from
// the robot's process) it simulates each possible first choice a number of times
// and picks the one with the least expected time to a goal (fouls charged extra). Like
// a person it corrects only clear mistakes (min_gain_s) and repeats its earlier advice
// in a state it has corrected before. Without the truth it approves.
class OraclePolicy : public Policy {
 public:
  explicit OraclePolicy(OracleConfig config);
  [[nodiscard]] std::optional<Answer> answer(const RequestView& request,
                                             const TruthView* truth) override;
  [[nodiscard]] bool wants_truth() const override { return true; }
  [[nodiscard]] std::string name() const override { return "oracle"; }

 private:
  OracleConfig config_;
  std::unique_ptr<sim::ActionEvaluator> evaluator_;
};

// The simulator's world rebuilt from a WorldTruth (default field and bodies).
[[nodiscard]] sim::WorldState world_from_truth(const TruthView& truth);

}  // namespace cdemo::station
