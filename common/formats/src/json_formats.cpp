#include "cdemo/formats/json_formats.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include "cdemo/core/free_space.hpp"
#include "cdemo/formats/config_files.hpp"
#include "cdemo/formats/input.hpp"
#include "cdemo/util/output_file.hpp"

namespace cdemo::formats {
namespace {

using nlohmann::json;

Error field_error(const std::string& field, const std::string& reason) {
  return Error{field + ": " + reason};
}

Result<double> get_number(const json& object, const char* key, bool required, double fallback) {
  const auto it = object.find(key);
  if (it == object.end()) {
    if (required) return field_error(key, "missing");
    return fallback;
  }
  if (!it->is_number())
    return field_error(key, "must be a number, got " + std::string(it->type_name()));
  return it->get<double>();
}

// Finite JSON numbers beyond float's range became infinities in the state and were
// reported as "infinite" (issue 26: 1e39).
bool beyond_float(double value) {
  return std::isfinite(value) && std::fabs(value) > std::numeric_limits<float>::max();
}

Error beyond_float_error(const std::string& field, const json& value) {
  return field_error(field, "beyond the range of a float (3.4e38), got " + short_dump(value));
}

// Integers the store keeps in SQLite (ids, revisions, times) must fit its signed 64 bits:
// a larger one would be stored as a negative number.
constexpr std::uint64_t kMaxStoredInteger = static_cast<std::uint64_t>(INT64_MAX);

Result<std::uint64_t> get_unsigned(const json& object, const char* key, bool required,
                                   std::uint64_t fallback,
                                   std::uint64_t maximum = kMaxStoredInteger) {
  const auto it = object.find(key);
  if (it == object.end()) {
    if (required) return field_error(key, "missing");
    return fallback;
  }
  std::optional<std::uint64_t> value;
  // nlohmann keeps integers it wrote from signed types as signed; accept those >= 0.
  if (it->is_number_unsigned()) value = it->get<std::uint64_t>();
  if (it->is_number_integer() && !it->is_number_unsigned() && it->get<std::int64_t>() >= 0) {
    value = static_cast<std::uint64_t>(it->get<std::int64_t>());
  }
  if (!value || *value > maximum) {
    return field_error(
        key, "must be an integer in [0, " + std::to_string(maximum) + "], got " + short_dump(*it));
  }
  return *value;
}

Result<std::string> get_string(const json& object, const char* key, bool required,
                               const std::string& fallback, std::size_t max_length) {
  const auto it = object.find(key);
  if (it == object.end()) {
    if (required) return field_error(key, "missing");
    return fallback;
  }
  if (!it->is_string()) return field_error(key, "must be a string");
  auto text = it->get<std::string>();
  if (text.size() > max_length) {
    return field_error(key, "longer than " + std::to_string(max_length) + " characters");
  }
  // A NUL or another control character would cut or garble the name in the store, the
  // logs and the station (issue 26).
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) {
      return field_error(key, "control character " + std::to_string(c) + " at byte " +
                                  std::to_string(i) + " (names are printable text)");
    }
  }
  return text;
}

Result<void> check_keys(const json& object, const std::set<std::string>& allowed,
                        const std::string& what) {
  for (const auto& [key, value] : object.items()) {
    if (allowed.count(key) == 0) return Error{what + ": unknown key '" + key + "'"};
  }
  return ok_result();
}

}  // namespace

Result<core::ObservedState> state_from_json(const json& j, const core::DecisionConfig& config) {
  if (!j.is_object()) return Error{"state must be a JSON object"};
  if (auto keys = check_keys(
          j, {"robot_id", "time_ns", "slot_dist", "goal_flags", "goal_angle", "goal_dist", "point"},
          "state");
      !keys) {
    return keys.error();
  }
  core::ObservedState state;
  const auto dist = j.find("slot_dist");
  if (dist == j.end()) return field_error("slot_dist", "missing");
  if (!dist->is_array()) return field_error("slot_dist", "must be an array of numbers");
  for (std::size_t i = 0; i < dist->size(); ++i) {
    const auto& v = (*dist)[i];
    if (!v.is_number()) {
      return field_error("slot_dist[" + std::to_string(i) + "]",
                         "must be a number, got " + short_dump(v));
    }
    if (beyond_float(v.get<double>())) {
      return beyond_float_error("slot_dist[" + std::to_string(i) + "]", v);
    }
    state.slot_dist.push_back(v.get<float>());
  }
  const auto flags = j.find("goal_flags");
  if (flags == j.end()) return field_error("goal_flags", "missing");
  if (!flags->is_array()) return field_error("goal_flags", "must be an array of booleans or 0/1");
  for (std::size_t i = 0; i < flags->size(); ++i) {
    const auto& v = (*flags)[i];
    if (v.is_boolean()) {
      state.goal_flags.push_back(v.get<bool>() ? 1 : 0);
    } else if (v.is_number_unsigned() && v.get<std::uint64_t>() <= 1) {
      state.goal_flags.push_back(static_cast<std::uint8_t>(v.get<std::uint64_t>()));
    } else {
      return field_error("goal_flags[" + std::to_string(i) + "]",
                         "must be true/false or 0/1, got " + short_dump(v));
    }
  }
  auto angle = get_number(j, "goal_angle", true, 0.0);
  if (!angle) return angle.error();
  auto range = get_number(j, "goal_dist", true, 0.0);
  if (!range) return range.error();
  auto robot = get_unsigned(j, "robot_id", false, 0, UINT32_MAX);
  if (!robot) return robot.error();
  auto time = get_unsigned(j, "time_ns", false, 0);
  if (!time) return time.error();
  if (beyond_float(angle.value())) return beyond_float_error("goal_angle", j.at("goal_angle"));
  if (beyond_float(range.value())) return beyond_float_error("goal_dist", j.at("goal_dist"));
  state.goal_angle = static_cast<float>(angle.value());
  state.goal_dist = static_cast<float>(range.value());
  state.robot_id = static_cast<std::uint32_t>(robot.value());
  state.time_ns = static_cast<std::int64_t>(time.value());
  if (auto valid = core::validate_state(state, config); !valid) return valid.error();
  return state;
}

json state_to_json(const core::ObservedState& state) {
  json flags = json::array();
  for (auto f : state.goal_flags) flags.push_back(f != 0);
  return json{{"robot_id", state.robot_id},     {"time_ns", state.time_ns},
              {"slot_dist", state.slot_dist},   {"goal_flags", flags},
              {"goal_angle", state.goal_angle}, {"goal_dist", state.goal_dist}};
}

Result<core::Correction> correction_from_json(const json& j, const core::DecisionConfig& config) {
  if (!j.is_object()) return Error{"correction must be a JSON object"};
  if (auto keys = check_keys(j,
                             {"id", "point", "state", "action", "slot", "author_robot", "teacher",
                              "created_ns", "revision", "version", "live", "kind"},
                             "correction");
      !keys) {
    return keys.error();
  }
  core::Correction c;
  auto id = get_unsigned(j, "id", true, 0);
  if (!id) return id.error();
  c.id = id.value();
  if (c.id == 0) return field_error("id", "must be positive");
  const std::string where = "correction " + std::to_string(c.id);
  auto point_text = get_string(j, "point", true, "", 32);
  if (!point_text) return Error{where + ": " + point_text.error().message};
  auto point = core::parse_decision_point(point_text.value());
  if (!point) return Error{where + ": point: " + point.error().message};
  c.point = point.value();
  const auto state = j.find("state");
  if (state == j.end()) return Error{where + ": state: missing"};
  auto parsed_state = state_from_json(*state, config);
  if (!parsed_state) return Error{where + ": state." + parsed_state.error().message};
  c.state = std::move(parsed_state).value();
  if (c.point == core::DecisionPoint::kAction) {
    if (j.contains("slot")) return Error{where + ": slot: not allowed for an action correction"};
    auto action_text = get_string(j, "action", true, "", 16);
    if (!action_text) return Error{where + ": " + action_text.error().message};
    auto action = core::parse_action(action_text.value());
    if (!action) return Error{where + ": action: " + action.error().message};
    c.choice.action = action.value();
    c.choice.slot = -1;
  } else {
    if (j.contains("action")) {
      return Error{where + ": action: not allowed for a dribble_direction correction"};
    }
    const auto slot = j.find("slot");
    if (slot == j.end()) return Error{where + ": slot: missing"};
    if (!slot->is_number_integer() || slot->get<std::int64_t>() < 0 ||
        slot->get<std::int64_t>() >= config.slot_count) {
      return Error{where + ": slot: must be an integer in [0, " +
                   std::to_string(config.slot_count - 1) + "], got " + short_dump(*slot)};
    }
    c.choice.action = core::Action::kDribble;
    c.choice.slot = slot->get<int>();
  }
  auto author = get_unsigned(j, "author_robot", false, 0, UINT32_MAX);
  if (!author) return Error{where + ": " + author.error().message};
  c.author_robot = static_cast<std::uint32_t>(author.value());
  auto teacher = get_string(j, "teacher", false, "", 64);
  if (!teacher) return Error{where + ": " + teacher.error().message};
  c.teacher = teacher.value();
  auto created = get_unsigned(j, "created_ns", false, 0);
  if (!created) return Error{where + ": " + created.error().message};
  c.created_ns = static_cast<std::int64_t>(created.value());
  auto revision = get_unsigned(j, "revision", false, 0);
  if (!revision) return Error{where + ": " + revision.error().message};
  c.revision = revision.value();
  auto version = get_unsigned(j, "version", false, 1, UINT32_MAX);
  if (!version || version.value() == 0) {
    return Error{where + ": version: must be an integer in [1, " + std::to_string(UINT32_MAX) +
                 "]"};
  }
  c.version = static_cast<std::uint32_t>(version.value());
  if (const auto live = j.find("live"); live != j.end()) {
    if (!live->is_boolean()) return Error{where + ": live: must be true or false"};
    c.live = live->get<bool>();
  }
  // Absent in every file written before approvals were kept: a correction.
  if (j.contains("kind")) {
    auto kind_text = get_string(j, "kind", true, "", 16);
    if (!kind_text) return Error{where + ": " + kind_text.error().message};
    auto kind = core::parse_correction_kind(kind_text.value());
    if (!kind) return Error{where + ": kind: " + kind.error().message};
    c.kind = kind.value();
  }
  return c;
}

json choice_to_json(core::DecisionPoint point, const core::Choice& choice) {
  if (point == core::DecisionPoint::kAction) return std::string(core::to_string(choice.action));
  return choice.slot;
}

json correction_to_json(const core::Correction& c) {
  json j{{"id", c.id},
         {"point", std::string(core::to_string(c.point))},
         {"state", state_to_json(c.state)},
         {"author_robot", c.author_robot},
         {"teacher", c.teacher},
         {"created_ns", c.created_ns},
         {"revision", c.revision},
         {"version", c.version},
         {"live", c.live}};
  if (c.point == core::DecisionPoint::kAction) {
    j["action"] = std::string(core::to_string(c.choice.action));
  } else {
    j["slot"] = c.choice.slot;
  }
  // Only approvals say so: a file of corrections reads as it did before approvals, and
  // a reader that does not know approvals refuses the key rather than take them for
  // corrections.
  if (c.kind == core::CorrectionKind::kApproval) j["kind"] = "approval";
  return j;
}

namespace {

Result<CorrectionsFile> corrections_header(const json& j) {
  if (!j.is_object()) return Error{"top level must be an object"};
  if (auto keys =
          check_keys(j, {"format", "version", "revision", "store_uuid", "corrections"}, "file");
      !keys) {
    return keys.error();
  }
  auto format = get_string(j, "format", true, "", 64);
  if (!format) return format.error();
  if (format.value() != kCorrectionsFormat) {
    return Error{"format: expected '" + std::string(kCorrectionsFormat) + "', got '" +
                 format.value() + "'"};
  }
  auto version = get_unsigned(j, "version", true, 0);
  if (!version) return version.error();
  if (version.value() != kCorrectionsVersion) {
    return Error{"version: this build reads version " + std::to_string(kCorrectionsVersion) +
                 ", file has " + std::to_string(version.value())};
  }
  CorrectionsFile file;
  auto revision = get_unsigned(j, "revision", false, 0);
  if (!revision) return revision.error();
  file.revision = revision.value();
  // A random 64-bit identity, kept as text in the store: the whole unsigned range.
  auto store_uuid = get_unsigned(j, "store_uuid", false, 0, UINT64_MAX);
  if (!store_uuid) return store_uuid.error();
  file.store_uuid = store_uuid.value();
  const auto list = j.find("corrections");
  if (list == j.end() || !list->is_array()) return Error{"corrections: missing or not an array"};
  return file;
}

}  // namespace

Result<CorrectionsFile> parse_corrections(const std::string& text,
                                          const core::DecisionConfig& config, BadEntries bad,
                                          const std::string& origin) {
  const std::string name = origin.empty() ? "(corrections)" : origin;
  auto parsed = parse_json_text(text, name, kCorrectionsFileLimits);
  if (!parsed) return parsed.error();
  const json& j = parsed.value();
  auto header = corrections_header(j);
  if (!header) return Error{name + ": " + header.error().message};
  CorrectionsFile file = std::move(header).value();
  const json& list = j.at("corrections");
  std::vector<std::size_t> entry_offsets;  // found only when an entry is bad
  std::set<std::uint64_t> seen;
  for (std::size_t i = 0; i < list.size(); ++i) {
    auto c = correction_from_json(list[i], config);
    std::string problem;
    if (!c) {
      problem = c.error().message;
    } else if (!seen.insert(c.value().id).second) {
      problem = "duplicate id " + std::to_string(c.value().id);
    } else {
      file.corrections.push_back(std::move(c).value());
      continue;
    }
    // The entries are the objects at depth 3: file { corrections [ { ...
    if (entry_offsets.empty()) entry_offsets = json_container_offsets(text, 3);
    const std::string where = i < entry_offsets.size()
                                  ? describe_position(name, position_at(text, entry_offsets[i]))
                                  : name;
    std::string message = where + ": corrections[" + std::to_string(i) + "]: " + problem;
    if (bad == BadEntries::kRefuse) return Error{std::move(message)};
    file.skipped.push_back(std::move(message));
  }
  return file;
}

Result<CorrectionsFile> read_corrections_file(const std::string& path,
                                              const core::DecisionConfig& config, BadEntries bad) {
  auto text = read_input_file(path, kCorrectionsFileLimits);
  if (!text) return text.error();
  return parse_corrections(text.value(), config, bad, path);
}

std::string corrections_to_text(const CorrectionsFile& file) {
  json list = json::array();
  for (const auto& c : file.corrections) list.push_back(correction_to_json(c));
  json j{{"format", kCorrectionsFormat},
         {"version", kCorrectionsVersion},
         {"revision", file.revision},
         {"corrections", list}};
  if (file.store_uuid != 0) j["store_uuid"] = file.store_uuid;
  return j.dump(2) + "\n";
}

Result<void> write_text_file_durably(const std::string& path, const std::string& text,
                                     const std::vector<std::string>& protected_paths) {
  return util::write_output_file(path, text, protected_paths);
}

Result<void> write_corrections_file(const std::string& path, const CorrectionsFile& file,
                                    const std::vector<std::string>& protected_paths) {
  return write_text_file_durably(path, corrections_to_text(file), protected_paths);
}

json decision_to_json(const core::Decision& d) {
  json match = nullptr;
  if (d.best_match) {
    match = json{{"correction_id", d.best_match->correction_id},
                 {"similarity", d.best_match->similarity},
                 {"choice", choice_to_json(d.point, d.best_match->choice)}};
  }
  return json{{"point", std::string(core::to_string(d.point))},
              {"hand_coded", choice_to_json(d.point, d.hand_coded)},
              {"best_match", match},
              {"final", choice_to_json(d.point, d.final_choice)},
              {"source", std::string(core::to_string(d.source))},
              {"reason", d.reason}};
}

}  // namespace cdemo::formats
