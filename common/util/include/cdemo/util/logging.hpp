#pragma once

#include <string>

#include "cdemo/core/result.hpp"

namespace cdemo::util {

// Sets up the process-wide spdlog logger on stderr: "[time] [level] [name] message".
// `level` is one of trace, debug, info, warn, error, critical, off.
[[nodiscard]] Result<void> init_logging(const std::string& program, const std::string& level);

// The same, appending to `log_file` instead when it is not empty (under systemd,
// stderr already goes to the journal).
[[nodiscard]] Result<void> init_logging(const std::string& program, const std::string& level,
                                        const std::string& log_file);

inline constexpr const char* kLogLevelHelp =
    "log level: trace, debug, info, warn, error, critical or off";

}  // namespace cdemo::util
