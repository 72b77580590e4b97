#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdemo/agent/trial_runner.hpp"

namespace cdemo::agent {

// "2:38", "6:34 - out", "3:45 - own goal", with " (2 fouls)" when there were fouls.
[[nodiscard]] std::string table_cell(const TrialRecord& record);

// The per-trial rows and the mean/std line of Table I, as printed by robot_agent.
[[nodiscard]] std::string format_results(const std::string& scenario, const std::string& mode,
                                         const std::vector<TrialRecord>& records);

// The same for scripts (docs/formats.md, "Trial results").
[[nodiscard]] nlohmann::json results_to_json(const std::string& scenario, const std::string& mode,
                                             std::uint32_t robot_id,
                                             const std::vector<TrialRecord>& records);

}  // namespace cdemo::agent
