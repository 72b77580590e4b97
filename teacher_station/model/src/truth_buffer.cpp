#include "cdemo/station/truth_buffer.hpp"

#include <algorithm>
#include <stdexcept>

namespace cdemo::station {

TruthBuffer::TruthBuffer(std::size_t per_robot) : per_robot_(per_robot) {
  if (per_robot_ == 0) throw std::invalid_argument("TruthBuffer: per_robot must be > 0");
}

void TruthBuffer::add(const TruthView& truth) {
  auto& truths = by_robot_[truth.robot_id];
  // A truth sent again for the same request replaces the old one.
  truths.erase(std::remove_if(truths.begin(), truths.end(),
                              [&](const TruthView& t) { return t.request_id == truth.request_id; }),
               truths.end());
  truths.push_back(truth);
  while (truths.size() > per_robot_) truths.pop_front();
}

std::optional<TruthView> TruthBuffer::take(std::uint32_t robot_id, std::uint64_t request_id) {
  auto robot = by_robot_.find(robot_id);
  if (robot == by_robot_.end()) return std::nullopt;
  auto& truths = robot->second;
  auto it = std::find_if(truths.begin(), truths.end(),
                         [&](const TruthView& t) { return t.request_id == request_id; });
  if (it == truths.end()) return std::nullopt;
  TruthView out = std::move(*it);
  truths.erase(it);
  if (truths.empty()) by_robot_.erase(robot);
  return out;
}

std::size_t TruthBuffer::size() const {
  std::size_t n = 0;
  for (const auto& [robot, truths] : by_robot_) n += truths.size();
  return n;
}

std::size_t TruthBuffer::size(std::uint32_t robot_id) const {
  auto it = by_robot_.find(robot_id);
  return it == by_robot_.end() ? 0 : it->second.size();
}

}  // namespace cdemo::station
