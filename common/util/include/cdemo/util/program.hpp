#pragma once

#include <functional>

namespace cdemo::util {

// The tail of every main(): validate the parsed options (an exception there is a
// usage error, exit 2), then run with SIGINT/SIGTERM turned into StopSignal (an
// exception there is a failure, exit 1). Logging must be set up first.
[[nodiscard]] int run_program(const std::function<void()>& validate,
                              const std::function<int()>& run);

}  // namespace cdemo::util
