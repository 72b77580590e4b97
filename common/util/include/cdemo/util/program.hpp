#pragma once

#include <functional>
#include <string>

namespace cdemo::util {

// The tail of every main(): validate the parsed options (an exception there is a
// usage error, exit 2), then run with SIGINT/SIGTERM turned into StopSignal (an
// exception there is a failure, exit 1). Logging must be set up first.
[[nodiscard]] int run_program(const std::function<void()>& validate,
                              const std::function<int()>& run);

// Throws std::invalid_argument ("<flag>: <path>: <why>") unless `path` can be written
// under util::write_output_file's rules (not a database or its side file, not a
// directory; a device or FIFO written through) and its folder, or the device, is
// writable. An empty path (the flag not given) passes.
void check_writable(const std::string& flag, const std::string& path);

}  // namespace cdemo::util
