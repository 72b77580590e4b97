#include "cdemo/replay/replay.hpp"

#include <istream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "cdemo/formats/json_formats.hpp"

namespace cdemo::replay {

using nlohmann::json;

ReplayStats replay_states(std::istream& in, std::ostream& out, std::ostream& err,
                          const core::CorrectiveDecider& decider,
                          const core::CorrectionLookup& corrections) {
  ReplayStats stats;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    ++stats.lines;
    const json input = json::parse(line, nullptr, false);
    if (input.is_discarded()) {
      err << "line " << number << ": not valid JSON\n";
      ++stats.failed;
      continue;
    }
    auto state = formats::state_from_json(input, decider.config());
    if (!state) {
      err << "line " << number << ": " << state.error().message << "\n";
      ++stats.failed;
      continue;
    }
    json decisions = json::array();
    if (const auto point = input.find("point"); point != input.end()) {
      auto parsed = point->is_string() ? core::parse_decision_point(point->get<std::string>())
                                       : Result<core::DecisionPoint>(Error{"must be a string"});
      if (!parsed) {
        err << "line " << number << ": point: " << parsed.error().message << "\n";
        ++stats.failed;
        continue;
      }
      decisions.push_back(
          formats::decision_to_json(decider.decide(parsed.value(), state.value(), &corrections)));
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
