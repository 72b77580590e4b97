#include "cdemo/formats/config_files.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

namespace cdemo::formats {
namespace {

template <typename T>
Result<T> scalar(const YAML::Node& node, const std::string& key, const std::string& type) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    return Error{key + ": must be " + type + ", got '" + YAML::Dump(node) + "'"};
  }
}

template <typename Enum>
Result<Enum> choice(const YAML::Node& node, const std::string& key,
                    std::initializer_list<std::pair<const char*, Enum>> options) {
  auto text = scalar<std::string>(node, key, "a string");
  if (!text) return text.error();
  std::string allowed;
  for (const auto& [name, value] : options) {
    if (text.value() == name) return value;
    allowed += (allowed.empty() ? "" : ", ") + std::string(name);
  }
  return Error{key + ": unknown value '" + text.value() + "' (expected " + allowed + ")"};
}

Result<core::DecisionConfig> from_node(const YAML::Node& root) {
  core::DecisionConfig config;
  if (!root || root.IsNull()) return config;
  if (!root.IsMap()) return Error{"top level must be a mapping of keys to values"};
  const std::set<std::string> known{"gamma",
                                    "k",
                                    "tau",
                                    "slot_count",
                                    "max_range_m",
                                    "neighbour_weights",
                                    "exponent",
                                    "goal_slot_counting",
                                    "goal_slot_rule",
                                    "slot_replay",
                                    "foul_memory"};
  for (const auto& item : root) {
    const auto key = item.first.as<std::string>();
    if (known.count(key) == 0) return Error{key + ": unknown key"};
    const YAML::Node& v = item.second;
    if (key == "gamma" || key == "k" || key == "tau" || key == "max_range_m") {
      auto number = scalar<double>(v, key, "a number");
      if (!number) return number.error();
      double& slot = key == "gamma" ? config.gamma
                     : key == "k"   ? config.k
                     : key == "tau" ? config.tau
                                    : config.max_range_m;
      slot = number.value();
    } else if (key == "slot_count") {
      auto number = scalar<int>(v, key, "an integer");
      if (!number) return number.error();
      config.slot_count = number.value();
    } else if (key == "neighbour_weights") {
      if (!v.IsSequence() || v.size() != 3) return Error{key + ": must be a list of 3 numbers"};
      for (std::size_t i = 0; i < 3; ++i) {
        auto w = scalar<double>(v[i], key + "[" + std::to_string(i) + "]", "a number");
        if (!w) return w.error();
        config.neighbour_weights[i] = w.value();
      }
    } else if (key == "exponent") {
      auto e = choice<core::SimilarityExponent>(v, key,
                                                {{"squared", core::SimilarityExponent::kSquared},
                                                 {"linear", core::SimilarityExponent::kLinear}});
      if (!e) return e.error();
      config.exponent = e.value();
    } else if (key == "goal_slot_counting") {
      auto e = choice<core::GoalSlotCounting>(
          v, key,
          {{"twice", core::GoalSlotCounting::kTwice}, {"once", core::GoalSlotCounting::kOnce}});
      if (!e) return e.error();
      config.goal_slot_counting = e.value();
    } else if (key == "goal_slot_rule") {
      auto e = choice<core::GoalSlotRule>(
          v, key,
          {{"contains_goal_centre", core::GoalSlotRule::kContainsGoalCentre},
           {"middle_flagged", core::GoalSlotRule::kMiddleFlagged}});
      if (!e) return e.error();
      config.goal_slot_rule = e.value();
    } else if (key == "foul_memory") {
      auto flag = scalar<bool>(v, key, "true or false");
      if (!flag) return flag.error();
      config.reuse.foul_memory = flag.value();
    } else if (key == "slot_replay") {
      auto e = choice<core::SlotReplay>(v, key,
                                        {{"absolute", core::SlotReplay::kAbsolute},
                                         {"goal_relative", core::SlotReplay::kGoalRelative}});
      if (!e) return e.error();
      config.slot_replay = e.value();
    }
  }
  try {
    config.validate();
  } catch (const core::ConfigError& e) {
    return Error{e.what()};
  }
  return config;
}

}  // namespace

Result<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open for reading"};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Error{path + ": read failed"};
  return text.str();
}

Result<core::DecisionConfig> parse_decision_config(const std::string& text,
                                                   const std::string& origin) {
  try {
    auto config = from_node(YAML::Load(text));
    if (!config) return Error{origin + ": " + config.error().message};
    return config;
  } catch (const YAML::Exception& e) {
    return Error{origin + ": not valid YAML: " + e.what()};
  }
}

Result<core::DecisionConfig> load_decision_config(const std::string& path) {
  auto text = read_text_file(path);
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

}  // namespace cdemo::formats
