#include "cdemo/agent/report.hpp"

#include <fmt/format.h>

#include "cdemo/util/progress.hpp"

namespace cdemo::agent {

std::string table_cell(const TrialRecord& r) {
  std::string cell = util::format_minutes(r.time_s);
  if (r.outcome != sim::Outcome::kGoal) cell += " - " + std::string(sim::to_string(r.outcome));
  if (r.fouls > 0) cell += fmt::format(" ({} foul{})", r.fouls, r.fouls == 1 ? "" : "s");
  return cell;
}

std::string format_results(const std::string& scenario, const std::string& mode,
                           const std::vector<TrialRecord>& records) {
  std::string out = fmt::format("{} {}: {} trial{}\n", scenario, mode, records.size(),
                                records.size() == 1 ? "" : "s");
  out += fmt::format("{:>5}  {:<24} {:>5} {:>9} {:>11} {:>8}\n", "trial", "time", "kicks",
                     "decisions", "corrections", "teacher");
  for (const auto& r : records) {
    out += fmt::format("{:>5}  {:<24} {:>5} {:>9} {:>11} {:>8}\n", r.trial + 1, table_cell(r),
                       r.kicks, r.decisions, r.corrections_used, r.teacher_answers);
  }
  for (const auto& r : records) {
    if (!r.stuck_cause.empty())
      out += fmt::format("trial {} timed out: {}\n", r.trial + 1, r.stuck_cause);
  }
  const auto s = summarize(records);
  if (s.goals == 0) {
    out += "no goal: mean and std undefined\n";
  } else {
    out += fmt::format("mean {}  std {}  over {} of {} trials that scored\n",
                       util::format_minutes(s.mean_s), util::format_minutes(s.std_s), s.goals,
                       s.trials);
  }
  return out;
}

nlohmann::json results_to_json(const std::string& scenario, const std::string& mode,
                               std::uint32_t robot_id, const std::vector<TrialRecord>& records) {
  nlohmann::json trials = nlohmann::json::array();
  for (const auto& r : records) {
    trials.push_back({{"trial", r.trial},
                      {"seed", r.seed},
                      {"outcome", std::string(sim::to_string(r.outcome))},
                      {"time_s", r.time_s},
                      {"time", util::format_minutes(r.time_s)},
                      {"fouls", r.fouls},
                      {"kicks", r.kicks},
                      {"decisions", r.decisions},
                      {"corrections_used", r.corrections_used},
                      {"teacher_answers", r.teacher_answers},
                      {"deadline_fallbacks", r.deadline_fallbacks},
                      {"frames", r.frames},
                      {"time_limit_s", r.time_limit_s},
                      {"first_choice", r.first_choice},
                      {"stuck_cause", r.stuck_cause},
                      {"wall_s", r.wall_s}});
  }
  const auto s = summarize(records);
  return {{"scenario", scenario},
          {"mode", mode},
          {"robot_id", robot_id},
          {"trials", trials},
          {"summary",
           {{"trials", s.trials},
            {"goals", s.goals},
            {"mean_s", s.mean_s},
            {"std_s", s.std_s},
            {"stuck", s.stuck}}}};
}

}  // namespace cdemo::agent
