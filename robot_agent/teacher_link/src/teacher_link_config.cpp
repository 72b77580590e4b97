#include "cdemo/teacher_link/teacher_link_config.hpp"

#include <cmath>
#include <string>

#include "cdemo/core/decision_config.hpp"

namespace cdemo::teacher_link {

std::string_view to_string(TeacherMode mode) { return mode == TeacherMode::kDemo ? "demo" : "ask"; }

std::string_view to_string(DeadlineFallback fallback) {
  return fallback == DeadlineFallback::kHandCoded ? "hand-coded" : "corrected";
}

Result<TeacherMode> parse_teacher_mode(std::string_view text) {
  if (text == "demo") return TeacherMode::kDemo;
  if (text == "ask") return TeacherMode::kAsk;
  return Error{"unknown teacher mode '" + std::string(text) + "' (expected demo or ask)"};
}

Result<DeadlineFallback> parse_deadline_fallback(std::string_view text) {
  if (text == "hand-coded" || text == "ha") return DeadlineFallback::kHandCoded;
  if (text == "corrected" || text == "ha+cd") return DeadlineFallback::kCorrected;
  return Error{"unknown deadline fallback '" + std::string(text) +
               "' (expected hand-coded or corrected)"};
}

void TeacherLinkConfig::validate() const {
  if (deadline.count() <= 0) throw core::ConfigError("deadline", "must be positive");
  if (deadline > std::chrono::minutes(10)) {
    throw core::ConfigError("deadline", "must be at most 10 minutes");
  }
  if (!std::isfinite(ask_band) || ask_band < 0.0 || ask_band > 1.0) {
    throw core::ConfigError("ask_band", "must be in [0, 1]");
  }
  if (republish.count() <= 0) throw core::ConfigError("republish", "must be positive");
  if (remembered_requests == 0) {
    throw core::ConfigError("remembered_requests", "must be positive");
  }
}

}  // namespace cdemo::teacher_link
