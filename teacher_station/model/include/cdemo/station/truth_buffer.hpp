#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>

#include "cdemo/station/views.hpp"

namespace cdemo::station {

// World truths that came before their request, held until the request comes. An
// ask-mode robot publishes a truth before every decision, also the ones it does not
// ask about, so most truths are never claimed: each robot keeps only its newest
// `per_robot` truths, dropped oldest first, and a chatty robot cannot push out
// another robot's truth.
class TruthBuffer {
 public:
  // Throws std::invalid_argument for per_robot 0.
  explicit TruthBuffer(std::size_t per_robot = 16);

  void add(const TruthView& truth);
  // The truth for (robot, request), removed from the buffer; nullopt if none is held.
  [[nodiscard]] std::optional<TruthView> take(std::uint32_t robot_id, std::uint64_t request_id);
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] std::size_t size(std::uint32_t robot_id) const;

 private:
  std::size_t per_robot_;
  std::map<std::uint32_t, std::deque<TruthView>> by_robot_;  // oldest first
};

}  // namespace cdemo::station
