#include "cdemo/replay/replay.hpp"

#include <istream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "cdemo/formats/input.hpp"
#include "cdemo/formats/json_formats.hpp"

namespace cdemo::replay {

using nlohmann::json;

ReplayStats replay_states(std::istream& in, std::ostream& out, std::ostream& err,
                          const core::CorrectiveDecider& decider,
                          const core::CorrectionLookup& corrections, const std::string& origin) {
  ReplayStats stats;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    ++stats.lines;
    const std::string where = origin + ":" + std::to_string(number);
    auto parsed = formats::parse_json_text(line, origin, formats::kSmallFileLimits, number);
    if (!parsed) {
      err << parsed.error().message << "\n";
      ++stats.failed;
      continue;
    }
    const json& input = parsed.value();
    auto state = formats::state_from_json(input, decider.config());
    if (!state) {
      err << where << ": " << state.error().message << "\n";
      ++stats.failed;
      continue;
    }
    json decisions = json::array();
    if (const auto point = input.find("point"); point != input.end()) {
      auto point_parsed = point->is_string()
                              ? core::parse_decision_point(point->get<std::string>())
                              : Result<core::DecisionPoint>(Error{"must be a string"});
      if (!point_parsed) {
        err << where << ": point: " << point_parsed.error().message << "\n";
        ++stats.failed;
        continue;
      }
      decisions.push_back(formats::decision_to_json(
          decider.decide(point_parsed.value(), state.value(), &corrections)));
    } else {
      const auto action = decider.decide(core::DecisionPoint::kAction, state.value(), &corrections);
      decisions.push_back(formats::decision_to_json(action));
      if (action.final_choice.action == core::Action::kDribble) {
        decisions.push_back(formats::decision_to_json(
            decider.decide(core::DecisionPoint::kDribbleDirection, state.value(), &corrections)));
      }
    }
    out << json{{"line", number}, {"robot_id", state.value().robot_id}, {"decisions", decisions}}
               .dump()
        << "\n";
    ++stats.decided;
  }
  return stats;
}

}  // namespace cdemo::replay
