#pragma once

#include <functional>
#include <string>

namespace cdemo::util {

// The tail of every main(): validate the parsed options (an exception there is a
// usage error, exit 2), then run with SIGINT/SIGTERM turned into StopSignal (an
// exception there is a failure, exit 1). Logging must be set up first.
[[nodiscard]] int run_program(const std::function<void()>& validate,
                              const std::function<int()>& run);

// Throws std::invalid_argument ("<flag>: <path>: <why>") unless `path` can be written:
// its folder exists and is writable, and it is not a directory or a read-only file.
// An empty path (the flag not given) passes.
void check_writable(const std::string& flag, const std::string& path);

}  // namespace cdemo::util
