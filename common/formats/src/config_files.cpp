#include "cdemo/formats/config_files.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <map>
#include <optional>

#include "cdemo/formats/yaml_input.hpp"

namespace cdemo::formats {
namespace {

// A failure about one key; `at` gives the line and column.
struct KeyError {
  std::string key;
  std::string reason;
  YAML::Node at;
};

Result<double> number(const YAML::Node& node) { return yaml_number(node); }

Result<int> integer(const YAML::Node& node) {
  const std::string text = node.IsScalar() ? node.Scalar() : std::string();
  int value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) {
    return Error{"must be an integer, got '" + text.substr(0, 64) + "'"};
  }
  return value;
}

Result<bool> boolean(const YAML::Node& node) {
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    return Error{"must be true or false"};
  }
}

template <typename Enum>
Result<Enum> choice(const YAML::Node& node,
                    std::initializer_list<std::pair<const char*, Enum>> options) {
  if (!node.IsScalar()) return Error{"must be a string"};
  const std::string& text = node.Scalar();
  std::string allowed;
  for (const auto& [name, value] : options) {
    if (text == name) return value;
    allowed += (allowed.empty() ? "" : ", ") + std::string(name);
  }
  return Error{"unknown value '" + text.substr(0, 64) + "' (expected " + allowed + ")"};
}

// Stores a parsed value or reports why not.
template <typename T, typename Target>
std::optional<KeyError> assign(Result<T> parsed, Target& target, const std::string& key,
                               const YAML::Node& at) {
  if (!parsed) return KeyError{key, parsed.error().message, at};
  target = parsed.value();
  return std::nullopt;
}

std::optional<KeyError> apply_key(const std::string& key, const YAML::Node& v,
                                  core::DecisionConfig& config) {
  if (key == "gamma") return assign(number(v), config.gamma, key, v);
  if (key == "k") return assign(number(v), config.k, key, v);
  if (key == "tau") return assign(number(v), config.tau, key, v);
  if (key == "max_range_m") return assign(number(v), config.max_range_m, key, v);
  if (key == "slot_count") return assign(integer(v), config.slot_count, key, v);
  if (key == "foul_memory") return assign(boolean(v), config.reuse.foul_memory, key, v);
  if (key == "neighbour_weights") {
    if (!v.IsSequence() || v.size() != 3) return KeyError{key, "must be a list of 3 numbers", v};
    for (std::size_t i = 0; i < 3; ++i) {
      if (auto e = assign(number(v[i]), config.neighbour_weights[i],
                          key + "[" + std::to_string(i) + "]", v[i])) {
        return e;
      }
    }
    return std::nullopt;
  }
  if (key == "exponent") {
    return assign(
        choice<core::SimilarityExponent>(v, {{"squared", core::SimilarityExponent::kSquared},
                                             {"linear", core::SimilarityExponent::kLinear}}),
        config.exponent, key, v);
  }
  if (key == "goal_slot_counting") {
    return assign(choice<core::GoalSlotCounting>(v, {{"twice", core::GoalSlotCounting::kTwice},
                                                     {"once", core::GoalSlotCounting::kOnce}}),
                  config.goal_slot_counting, key, v);
  }
  if (key == "goal_slot_rule") {
    return assign(choice<core::GoalSlotRule>(
                      v, {{"contains_goal_centre", core::GoalSlotRule::kContainsGoalCentre},
                          {"middle_flagged", core::GoalSlotRule::kMiddleFlagged}}),
                  config.goal_slot_rule, key, v);
  }
  if (key == "slot_replay") {
    return assign(choice<core::SlotReplay>(v, {{"absolute", core::SlotReplay::kAbsolute},
                                               {"goal_relative", core::SlotReplay::kGoalRelative}}),
                  config.slot_replay, key, v);
  }
  return KeyError{key, "unknown key", v};
}

Result<core::DecisionConfig> from_node(const YAML::Node& root, const std::string& origin) {
  core::DecisionConfig config;
  if (!root || root.IsNull()) return config;
  if (!root.IsMap()) {
    return Error{yaml_where(origin, root) + ": top level must be a mapping of keys to values"};
  }
  std::map<std::string, YAML::Node> key_nodes;
  for (const auto& item : root) {
    const std::string key = item.first.IsScalar() ? item.first.Scalar() : "(not a string)";
    key_nodes.emplace(key, item.first);
    if (auto e = apply_key(key, item.second, config)) {
      const YAML::Node& at = e->reason == "unknown key" ? item.first : e->at;
      return Error{yaml_where(origin, at) + ": " + e->key + ": " + e->reason};
    }
  }
  try {
    config.validate();
  } catch (const core::ConfigError& e) {
    const auto it = key_nodes.find(e.key());
    return Error{(it == key_nodes.end() ? origin : yaml_where(origin, it->second)) + ": " +
                 e.what()};
  }
  return config;
}

}  // namespace

Result<std::string> read_text_file(const std::string& path) { return read_input_file(path); }

Result<core::DecisionConfig> parse_decision_config(const std::string& text,
                                                   const std::string& origin) {
  auto root = parse_yaml_text(text, origin, kSmallFileLimits);
  if (!root) return root.error();
  try {
    return from_node(root.value(), origin);
  } catch (const YAML::Exception& e) {
    return Error{origin + ": " + e.what()};
  }
}

Result<core::DecisionConfig> load_decision_config(const std::string& path) {
  auto text = read_input_file(path, kSmallFileLimits);
  if (!text) return text.error();
  return parse_decision_config(text.value(), path);
}

std::string decision_config_to_yaml(const core::DecisionConfig& c) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "gamma" << YAML::Value << c.gamma;
  out << YAML::Key << "k" << YAML::Value << c.k;
  out << YAML::Key << "tau" << YAML::Value << c.tau;
  out << YAML::Key << "slot_count" << YAML::Value << c.slot_count;
  out << YAML::Key << "max_range_m" << YAML::Value << c.max_range_m;
  out << YAML::Key << "neighbour_weights" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << c.neighbour_weights[0] << c.neighbour_weights[1] << c.neighbour_weights[2] << YAML::EndSeq;
  out << YAML::Key << "exponent" << YAML::Value
      << (c.exponent == core::SimilarityExponent::kSquared ? "squared" : "linear");
  out << YAML::Key << "goal_slot_counting" << YAML::Value
      << (c.goal_slot_counting == core::GoalSlotCounting::kTwice ? "twice" : "once");
  out << YAML::Key << "goal_slot_rule" << YAML::Value
      << (c.goal_slot_rule == core::GoalSlotRule::kContainsGoalCentre ? "contains_goal_centre"
                                                                      : "middle_flagged");
  out << YAML::Key << "slot_replay" << YAML::Value
      << (c.slot_replay == core::SlotReplay::kAbsolute ? "absolute" : "goal_relative");
  out << YAML::Key << "foul_memory" << YAML::Value << c.reuse.foul_memory;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Result<core::DecisionConfig> decision_config_or_default(const std::string& path) {
  if (path.empty()) return core::DecisionConfig{};
  return load_decision_config(path);
}

}  // namespace cdemo::formats
