#pragma once

#include <chrono>

#include "cdemo/dds/participant.hpp"

namespace cdemo::store_app {

// `corrections_store status`: waits up to `timeout` for a store's StoreStatus on the
// domain and prints its health, revision and live count. Exit code for monitoring: 0
// healthy, 1 degraded, stopping or unhealthy, 2 no store reachable within `timeout`.
[[nodiscard]] int print_status(const dds::DdsOptions& options, std::chrono::milliseconds timeout);

}  // namespace cdemo::store_app
