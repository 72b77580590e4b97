#pragma once

#include <string>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/result.hpp"

namespace cdemo::formats {

// Loads a DecisionConfig from a YAML (or JSON) file. Keys left out keep the paper's
// defaults; an unknown key, a wrong type or an invalid value is an error that
// names the file and the key.
[[nodiscard]] Result<core::DecisionConfig> load_decision_config(const std::string& path);
// The programs' --config: the paper's defaults when `path` is empty, else
// load_decision_config(path).
[[nodiscard]] Result<core::DecisionConfig> decision_config_or_default(const std::string& path);
[[nodiscard]] Result<core::DecisionConfig> parse_decision_config(const std::string& text,
                                                                 const std::string& origin);
[[nodiscard]] std::string decision_config_to_yaml(const core::DecisionConfig& config);

// Reads a whole file, or says why not.
[[nodiscard]] Result<std::string> read_text_file(const std::string& path);

}  // namespace cdemo::formats
