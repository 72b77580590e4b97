#pragma once

#include <chrono>
#include <string>
#include <string_view>

#include "cdemo/core/result.hpp"

namespace cdemo::teacher_link {

// The two modes in which a robot asks a teacher.
enum class TeacherMode {
  kDemo,  // Section IV-A: ask at every decision point
  kAsk,   // like ha+cd, but ask where the stored corrections are not decisive
};

// What a robot does when no valid answer comes before its deadline.
enum class DeadlineFallback {
  kHandCoded,  // Algorithms 1 and 2
  kCorrected,  // the ha+cd choice (hand-coded patched by a stored correction above tau)
};

[[nodiscard]] std::string_view to_string(TeacherMode mode);
[[nodiscard]] std::string_view to_string(DeadlineFallback fallback);
[[nodiscard]] Result<TeacherMode> parse_teacher_mode(std::string_view text);
[[nodiscard]] Result<DeadlineFallback> parse_deadline_fallback(std::string_view text);

struct TeacherLinkConfig {
  // How long the robot waits for its teacher at one decision point.
  std::chrono::milliseconds deadline{3000};
  DeadlineFallback demo_fallback = DeadlineFallback::kHandCoded;
  DeadlineFallback ask_fallback = DeadlineFallback::kCorrected;
  // Ask mode also asks when the best similarity lies within this distance of tau,
  // where the reuse rule is least sure of itself.
  double ask_band = 0.05;
  // While it waits, the robot publishes its request again this often, so that a
  // station that starts or restarts late still sees it (stations de-duplicate by
  // (robot, incarnation, request id)).
  std::chrono::milliseconds republish{1000};
  // How many answered request ids are remembered to tell a late answer from a
  // bogus one.
  std::size_t remembered_requests = 1024;

  [[nodiscard]] DeadlineFallback fallback(TeacherMode mode) const {
    return mode == TeacherMode::kDemo ? demo_fallback : ask_fallback;
  }
  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

}  // namespace cdemo::teacher_link
