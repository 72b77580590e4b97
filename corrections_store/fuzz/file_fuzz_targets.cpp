#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "cdemo/core/free_space.hpp"
#include "cdemo/core/reuse.hpp"
#include "cdemo/formats/config_files.hpp"
#include "cdemo/formats/input.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "cdemo/replay/replay.hpp"
#include "cdemo/sim/scenario.hpp"
#include "input_fuzz_checks.hpp"
#include "input_fuzz_targets.hpp"

// The file readers' fuzz entry points; without the store, so that they build and run
// on their own (the store's checks of a parsed file are store_fuzz_import's and
// store_fuzz_cli_import's).
namespace cdemo::input_fuzz {
namespace {

// Every correction a reader hands on has a valid state and no 64-bit field that would
// be stored negative.
void require_valid(const std::vector<core::Correction>& corrections) {
  for (const auto& c : corrections) {
    require(c.state.time_ns >= 0 && c.created_ns >= 0 && c.id > 0 &&
                c.id <= static_cast<std::uint64_t>(INT64_MAX) &&
                c.revision <= static_cast<std::uint64_t>(INT64_MAX),
            "no 64-bit field is stored negative");
    require(core::validate_state(c.state, config()).ok(), "a parsed correction's state validates");
  }
}

void corrections_both_ways(const std::string& text) {
  const std::string origin = "fuzz.json";
  auto strict = formats::parse_corrections(text, config(), formats::BadEntries::kRefuse, origin);
  auto lenient = formats::parse_corrections(text, config(), formats::BadEntries::kSkip, origin);
  require(!strict.ok() || lenient.ok(), "skipping bad entries reads whatever strict reads");
  if (!strict) require_named(strict.error(), origin, "a refused file names itself");
  if (!lenient) {
    require_named(lenient.error(), origin, "a refused file names itself");
    return;
  }
  require_valid(lenient.value().corrections);
  for (const auto& skipped : lenient.value().skipped) {
    require(starts_with(skipped, origin + ":"), "a skipped entry names file, line and column");
  }
  if (strict) {
    require(lenient.value().skipped.empty() &&
                lenient.value().corrections.size() == strict.value().corrections.size(),
            "a file strict accepts has nothing to skip");
  }
}

}  // namespace

int json_readers(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  corrections_both_ways(text);
  auto any = formats::parse_json_text(text, "any.json");
  if (!any) require_named(any.error(), "any.json:", "a syntax error names line and column");
  // The replay tool on the text as a states file.
  std::istringstream in(text);
  std::ostringstream out;
  std::ostringstream err;
  const core::CorrectiveDecider decider(config());
  const core::CorrectionDatabase empty(config());
  const auto stats = replay::replay_states(in, out, err, decider, empty, "states.jsonl");
  require(stats.decided + stats.failed == stats.lines, "every states line is answered or refused");
  return 0;
}

int yaml_readers(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto decision = formats::parse_decision_config(text, "decision.yaml");
  if (!decision) require_named(decision.error(), "decision.yaml", "a config error names the file");
  if (decision) decision.value().validate();  // throws (a finding) if a bad value got through
  auto scenario = sim::parse_scenario(text, "scenario.yaml");
  if (!scenario)
    require_named(scenario.error(), "scenario.yaml", "a scenario error names the file");
  if (scenario) {
    const double limit = scenario.value().time_limit_s;
    require(limit >= 1.0 && limit <= 86400.0, "a scenario's time limit is in range");
  }
  return 0;
}

}  // namespace cdemo::input_fuzz
