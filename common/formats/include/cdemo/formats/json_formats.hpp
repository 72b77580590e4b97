#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/reuse.hpp"
#include "cdemo/core/types.hpp"

// The JSON formats of docs/formats.md: observed states (one per JSON Lines line),
// corrections files, and the replay tool's output. Every parser checks types and
// ranges and names the offending field.
namespace cdemo::formats {

inline constexpr const char* kCorrectionsFormat = "cdemo-corrections";
inline constexpr int kCorrectionsVersion = 1;

struct CorrectionsFile {
  std::uint64_t revision = 0;  // store revision the file was exported at, 0 if unknown
  std::vector<core::Correction> corrections;
  // StoreStatus.store_uuid of the database the revision belongs to, 0 if unknown
  // (written only when known, so files without it read as before).
  std::uint64_t store_uuid = 0;
  // BadEntries::kSkip only: one message per entry left out, naming where and why.
  std::vector<std::string> skipped;
};

// What a bad entry of a corrections file does: refuse the whole file (import, replay),
// or leave that entry out and keep the good ones (a robot's cache and corrections).
enum class BadEntries { kRefuse, kSkip };

// Parses and validates (validate_state) an observed state object.
[[nodiscard]] Result<core::ObservedState> state_from_json(const nlohmann::json& json,
                                                          const core::DecisionConfig& config);
[[nodiscard]] nlohmann::json state_to_json(const core::ObservedState& state);

[[nodiscard]] Result<core::Correction> correction_from_json(const nlohmann::json& json,
                                                            const core::DecisionConfig& config);
[[nodiscard]] nlohmann::json correction_to_json(const core::Correction& correction);

// Parses a whole corrections file (bounded: formats/input.hpp); a duplicate id is a bad
// entry. Errors start with "origin:line:column:"; origin names the text in them.
[[nodiscard]] Result<CorrectionsFile> parse_corrections(const std::string& text,
                                                        const core::DecisionConfig& config,
                                                        BadEntries bad = BadEntries::kRefuse,
                                                        const std::string& origin = "");
[[nodiscard]] Result<CorrectionsFile> read_corrections_file(const std::string& path,
                                                            const core::DecisionConfig& config,
                                                            BadEntries bad = BadEntries::kRefuse);
[[nodiscard]] std::string corrections_to_text(const CorrectionsFile& file);
// Atomic and durable (write_text_file_durably): a crash leaves the old or the new file.
[[nodiscard]] Result<void> write_corrections_file(
    const std::string& path, const CorrectionsFile& file,
    const std::vector<std::string>& protected_paths = {});
// util::write_output_file: a temporary file beside the target, fsync'd, renamed over it,
// the folder fsync'd; never onto an SQLite database, its side files or
// `protected_paths`; a symlink followed; a device or FIFO written through.
[[nodiscard]] Result<void> write_text_file_durably(
    const std::string& path, const std::string& text,
    const std::vector<std::string>& protected_paths = {});

[[nodiscard]] nlohmann::json choice_to_json(core::DecisionPoint point, const core::Choice& choice);
[[nodiscard]] nlohmann::json decision_to_json(const core::Decision& decision);

}  // namespace cdemo::formats
