#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

#include "cdemo/dds/participant.hpp"

namespace cdemo::agent {

// `robot_agent status`: reads the RobotStatus of the robots alive on the domain (or of
// one robot) for up to `timeout`, and prints one line per robot. Exit code for
// monitoring: 0 every robot found is fine, 1 a robot holds teacher revisions that no
// store has acknowledged while it sees no store (they are at risk), 2 no robot (or not
// the one asked for) within `timeout`.
[[nodiscard]] int print_robot_status(const dds::DdsOptions& options,
                                     std::optional<std::uint32_t> robot_id,
                                     std::chrono::milliseconds timeout);

}  // namespace cdemo::agent
