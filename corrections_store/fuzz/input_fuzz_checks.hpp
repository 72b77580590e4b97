#pragma once

// The checks the input fuzz targets share (file_fuzz_targets.cpp, input_fuzz_targets.cpp).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/result.hpp"

namespace cdemo::input_fuzz {

inline const core::DecisionConfig& config() {
  static const core::DecisionConfig c;
  return c;
}

// Says which invariant broke before aborting, since the stack trace of a Release
// build often has only the function.
inline void require(bool condition, const char* invariant) {
  if (condition) return;
  std::fprintf(stderr, "input_fuzz: invariant broken: %s\n", invariant);
  std::abort();
}

inline bool starts_with(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

// An error names its origin first, and is never empty after it.
inline void require_named(const Error& error, const std::string& origin, const char* invariant) {
  require(starts_with(error.message, origin) && error.message.size() > origin.size() + 1,
          invariant);
}

}  // namespace cdemo::input_fuzz
