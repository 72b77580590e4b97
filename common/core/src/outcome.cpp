#include "cdemo/core/outcome.hpp"

namespace cdemo::core {

std::string_view to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kNone:
      return "running";
    case Outcome::kGoal:
      return "goal";
    case Outcome::kOwnGoal:
      return "own goal";
    case Outcome::kOut:
      return "out";
    case Outcome::kMissed:
      return "missed";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "unknown";
}

bool is_terminal(Outcome outcome) { return outcome != Outcome::kNone; }

}  // namespace cdemo::core
