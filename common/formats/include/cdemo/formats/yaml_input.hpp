#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <string_view>

#include "cdemo/core/result.hpp"
#include "cdemo/formats/input.hpp"

// Bounded YAML: size and nesting are checked before yaml-cpp (recursive) parses, and
// the tree is walked once to refuse what yaml-cpp accepts silently: a key given twice.
namespace cdemo::formats {

// Refuses YAML nested deeper than max_depth (flow brackets counted everywhere, block
// levels by indentation and "- "/"? " indicators), or with more than 1024 brackets in
// all, without recursing.
[[nodiscard]] Result<void> check_yaml_depth(std::string_view text, const std::string& origin,
                                            std::size_t max_depth);

// Size and depth check, parse, then refuse duplicate keys and more than a bounded number
// of nodes (aliases can make a small file a huge tree). Errors read
// "origin:line:column: what".
[[nodiscard]] Result<YAML::Node> parse_yaml_text(std::string_view text, const std::string& origin,
                                                 const InputLimits& limits = kSmallFileLimits);
[[nodiscard]] Result<YAML::Node> parse_yaml_file(const std::string& path,
                                                 const InputLimits& limits = kSmallFileLimits);

// "origin:line:column" of a node (of the file's start when yaml-cpp has no mark).
[[nodiscard]] std::string yaml_where(const std::string& origin, const YAML::Node& node);

// A finite, normal (or zero) number: yaml-cpp and from_chars accept 1e-320 and the like,
// which no setting means. The error says what was given.
[[nodiscard]] Result<double> yaml_number(const YAML::Node& node);

}  // namespace cdemo::formats
