#include "cdemo/replay/session_replay.hpp"

#include <nlohmann/json.hpp>
#include <ostream>

#include "cdemo/formats/json_formats.hpp"

namespace cdemo::replay {

using nlohmann::json;

SessionReplayStats replay_session(const session::Session& recorded,
                                  const core::CorrectiveDecider& decider, std::ostream& out,
                                  bool all) {
  SessionReplayStats stats;
  core::CorrectionDatabase taught(decider.config());
  std::uint64_t next_id = 1;
  for (const auto& answer : recorded.answers) {
    const session::Request* request = recorded.request_of(answer);
    ++stats.answers;
    const auto decision = decider.decide(answer.point, request->state, &taught);
    const core::Choice proposal =
        request->mode == "ask" ? decision.final_choice : decision.hand_coded;
    const bool revise = !(proposal == answer.choice);
    const bool changed = revise != answer.revise;
    if (changed) {
      ++stats.changed;
      ++(answer.revise ? stats.revisions_to_approve : stats.approvals_to_revise);
    }
    if (changed || all) {
      out << json{{"robot", answer.robot},
                  {"request_id", answer.request_id},
                  {"trial", request->trial},
                  {"sim_time_s", request->sim_time_s},
                  {"point", std::string(core::to_string(answer.point))},
                  {"recorded",
                   {{"proposal", formats::choice_to_json(answer.point, request->proposal)},
                    {"verdict", answer.revise ? "revise" : "approve"},
                    {"choice", formats::choice_to_json(answer.point, answer.choice)}}},
                  {"replayed",
                   {{"proposal", formats::choice_to_json(answer.point, proposal)},
                    {"verdict", revise ? "revise" : "approve"},
                    {"decision", formats::decision_to_json(decision)}}},
                  {"changed", changed}}
                 .dump()
          << "\n";
    }
    if (answer.revise) {
      core::Correction c;
      c.id = next_id++;
      c.point = answer.point;
      c.state = request->state;
      c.choice = answer.choice;
      c.author_robot = answer.robot;
      (void)taught.apply(c);
    }
  }
  out << json{{"summary",
               {{"answers", stats.answers},
                {"changed", stats.changed},
                {"approvals_that_would_need_a_revision", stats.approvals_to_revise},
                {"revisions_no_longer_needed", stats.revisions_to_approve},
                {"corrections_taught", next_id - 1}}}}
             .dump()
      << "\n";
  return stats;
}

}  // namespace cdemo::replay
