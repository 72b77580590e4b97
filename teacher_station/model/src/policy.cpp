#include "cdemo/station/policy.hpp"

#include <cstdlib>
#include <stdexcept>

namespace cdemo::station {

std::optional<Answer> ApproveAllPolicy::answer(const RequestView& request,
                                               const TruthView* /*truth*/) {
  return Answer{request.robot_id, request.request_id, request.incarnation, false, {}};
}

Answer revise_answer(const RequestView& request) {
  Answer answer{request.robot_id, request.request_id, request.incarnation, true, {}};
  if (request.point == core::DecisionPoint::kAction) {
    answer.revised.action = request.proposal.action == core::Action::kShoot ? core::Action::kDribble
                                                                            : core::Action::kShoot;
    answer.revised.slot = -1;
    return answer;
  }
  answer.revised.action = core::Action::kDribble;
  int best = -1;
  int best_gap = -1;
  float best_dist = -1.0F;
  for (int slot : request.offered_slots) {
    if (slot == request.proposal.slot) continue;
    const int gap = std::abs(slot - request.proposal.slot);
    const float dist = slot >= 0 && static_cast<std::size_t>(slot) < request.state.slot_dist.size()
                           ? request.state.slot_dist[static_cast<std::size_t>(slot)]
                           : 0.0F;
    if (gap > best_gap || (gap == best_gap && dist > best_dist)) {
      best = slot;
      best_gap = gap;
      best_dist = dist;
    }
  }
  // Only the proposed slot offered: nothing else to revise to.
  answer.revised.slot = best >= 0 ? best : request.proposal.slot;
  return answer;
}

std::optional<Answer> ReviseAllPolicy::answer(const RequestView& request,
                                              const TruthView* /*truth*/) {
  return revise_answer(request);
}

AlternatePolicy::AlternatePolicy(int period) : period_(period) {
  if (period_ < 1) throw std::invalid_argument("AlternatePolicy: period must be >= 1");
}

std::optional<Answer> AlternatePolicy::answer(const RequestView& request, const TruthView* truth) {
  ++count_;
  if (count_ % period_ == 0) return revise_.answer(request, truth);
  return Answer{request.robot_id, request.request_id, request.incarnation, false, {}};
}

std::vector<std::string> simple_policy_names() {
  return {"approve-all", "approve-after-truth", "revise-all", "alternate", "silent"};
}

std::unique_ptr<Policy> make_simple_policy(const std::string& name) {
  if (name == "approve-all") return std::make_unique<ApproveAllPolicy>();
  if (name == "approve-after-truth") return std::make_unique<ApproveAfterTruthPolicy>();
  if (name == "revise-all") return std::make_unique<ReviseAllPolicy>();
  if (name == "alternate") return std::make_unique<AlternatePolicy>(2);
  if (name == "silent") return std::make_unique<SilentPolicy>();
  return nullptr;
}

}  // namespace cdemo::station
