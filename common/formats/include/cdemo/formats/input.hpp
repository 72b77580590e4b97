#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "cdemo/core/result.hpp"

// Bounded input: every file and text the programs read goes through here, so that a
// hostile file (huge, nested 100,000 deep, a directory) is refused with an error that
// names the file, the line and the column, before any recursive parser sees it.
namespace cdemo::formats {

struct InputLimits {
  std::size_t max_bytes = std::size_t{64} << 20U;
  // Containers ([ or { in JSON; flow collections and block levels in YAML) open at once.
  // The project's formats need at most 5; nlohmann's parser and yaml-cpp's are recursive.
  std::size_t max_depth = 32;
};

// Configuration and scenario files, one JSON Lines line: small.
inline constexpr InputLimits kSmallFileLimits{std::size_t{1} << 20U, 32};
// Corrections files and caches: an export of a million corrections is about 1.5 GB.
inline constexpr InputLimits kCorrectionsFileLimits{std::size_t{2} << 30U, 32};

struct TextPosition {
  std::size_t line = 1;    // 1-based
  std::size_t column = 1;  // 1-based, in bytes
};

// Line and column of a byte offset (clamped to the text).
[[nodiscard]] TextPosition position_at(std::string_view text, std::size_t offset);
// "origin:line:column".
[[nodiscard]] std::string describe_position(const std::string& origin, TextPosition position);

// Reads a whole file within limits.max_bytes; a directory, a missing or unreadable file
// and an oversized one are errors naming the path.
[[nodiscard]] Result<std::string> read_input_file(const std::string& path,
                                                  const InputLimits& limits = {});

// Refuses JSON nested deeper than max_depth without recursing: a scan of the brackets
// outside strings. The error names origin:line:column of the first bracket too deep.
[[nodiscard]] Result<void> check_json_depth(std::string_view text, const std::string& origin,
                                            std::size_t max_depth);
// Byte offsets of the containers opened at exactly `depth` (the top level is 1), in
// order; for pointing an error at, say, the i-th entry of a list. Call on checked text.
[[nodiscard]] std::vector<std::size_t> json_container_offsets(std::string_view text,
                                                              std::size_t depth);

// Size and depth check, then parse. A syntax error reads
// "origin:line:column: not valid JSON: <what nlohmann saw>"; first_line is the line
// number of the text's first line (for one line of a JSON Lines file).
[[nodiscard]] Result<nlohmann::json> parse_json_text(std::string_view text,
                                                     const std::string& origin,
                                                     const InputLimits& limits = {},
                                                     std::size_t first_line = 1);
[[nodiscard]] Result<nlohmann::json> parse_json_file(const std::string& path,
                                                     const InputLimits& limits = {});

// A value for an error message: scalars as JSON, cut to max_chars; containers only by
// kind and size. Never recursive, so it is safe on any value.
[[nodiscard]] std::string short_dump(const nlohmann::json& value, std::size_t max_chars = 64);

}  // namespace cdemo::formats
