#include "cdemo/session/session.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "cdemo/formats/input.hpp"
#include "cdemo/formats/json_formats.hpp"

namespace cdemo::session {
namespace {

using nlohmann::json;

json choice_json(core::DecisionPoint point, const core::Choice& choice) {
  return formats::choice_to_json(point, choice);
}

json truth_to_json(const Truth& t) {
  json defenders = json::array();
  for (std::size_t i = 0; i < t.defender_x.size() && i < t.defender_y.size(); ++i) {
    defenders.push_back({t.defender_x[i], t.defender_y[i]});
  }
  return json{{"type", "truth"},
              {"robot", t.robot},
              {"request_id", t.request_id},
              {"scenario", t.scenario},
              {"attacker", {t.attacker_x, t.attacker_y, t.attacker_heading}},
              {"ball", {t.ball_x, t.ball_y}},
              {"defenders", defenders},
              {"elapsed_s", t.elapsed_s},
              {"time_limit_s", t.time_limit_s},
              {"seed", t.seed}};
}

json trial_to_json(const Trial& t) {
  return json{{"type", "trial"},        {"robot", t.robot},     {"trial", t.trial},
              {"scenario", t.scenario}, {"outcome", t.outcome}, {"time_s", t.time_s},
              {"fouls", t.fouls}};
}

// Field readers for one record; each error names the line and the field.
class Fields {
 public:
  Fields(const json& record, std::string where) : record_(record), where_(std::move(where)) {}

  [[nodiscard]] const json& at(const char* key) const {
    auto it = record_.find(key);
    if (it == record_.end()) throw std::invalid_argument(where_ + key + ": missing");
    return *it;
  }
  [[nodiscard]] bool has(const char* key) const { return record_.contains(key); }
  template <typename T>
  [[nodiscard]] T integer(const char* key) const {
    const auto& v = at(key);
    if (!v.is_number_integer() || v.get<long double>() < 0 ||
        v.get<long double>() > static_cast<long double>(std::numeric_limits<T>::max())) {
      throw std::invalid_argument(where_ + key + ": must be a non-negative integer, got " +
                                  formats::short_dump(v));
    }
    return v.get<T>();
  }
  [[nodiscard]] double number(const char* key) const {
    const auto& v = at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      throw std::invalid_argument(where_ + key + ": must be a finite number, got " +
                                  formats::short_dump(v));
    }
    return v.get<double>();
  }
  [[nodiscard]] std::string text(const char* key) const {
    const auto& v = at(key);
    if (!v.is_string()) {
      throw std::invalid_argument(where_ + key + ": must be a string, got " +
                                  formats::short_dump(v));
    }
    return v.get<std::string>();
  }
  [[nodiscard]] bool flag(const char* key) const {
    const auto& v = at(key);
    if (!v.is_boolean()) throw std::invalid_argument(where_ + key + ": must be true or false");
    return v.get<bool>();
  }
  [[nodiscard]] core::DecisionPoint point() const {
    auto p = core::parse_decision_point(text("point"));
    if (!p) throw std::invalid_argument(where_ + "point: " + p.error().message);
    return p.value();
  }
  [[nodiscard]] core::Choice choice(const char* key, core::DecisionPoint point,
                                    const core::DecisionConfig& config) const {
    const auto& v = at(key);
    core::Choice c;
    if (point == core::DecisionPoint::kAction) {
      auto a = v.is_string() ? core::parse_action(v.get<std::string>())
                             : Result<core::Action>(Error{"not a string"});
      if (!a) throw std::invalid_argument(where_ + key + ": must be \"shoot\" or \"dribble\"");
      c.action = a.value();
    } else {
      if (!v.is_number_integer() || v.get<long long>() < 0 ||
          v.get<long long>() >= config.slot_count) {
        throw std::invalid_argument(where_ + key + ": must be a slot in [0, " +
                                    std::to_string(config.slot_count - 1) + "], got " +
                                    formats::short_dump(v));
      }
      c.action = core::Action::kDribble;
      c.slot = v.get<int>();
    }
    return c;
  }
  [[nodiscard]] const std::string& where() const { return where_; }

 private:
  const json& record_;
  std::string where_;
};

Request request_from(const Fields& f, const core::DecisionConfig& config) {
  Request r;
  r.robot = f.integer<std::uint32_t>("robot");
  r.request_id = f.integer<std::uint64_t>("request_id");
  r.trial = f.integer<std::uint32_t>("trial");
  r.sim_time_s = f.number("sim_time_s");
  r.session_time_s = f.number("session_time_s");
  r.point = f.point();
  auto state = formats::state_from_json(f.at("state"), config);
  if (!state) throw std::invalid_argument(f.where() + "state: " + state.error().message);
  r.state = std::move(state).value();
  r.proposal = f.choice("proposal", r.point, config);
  r.reason = f.text("reason");
  if (!f.at("match").is_null()) {
    const Fields m(f.at("match"), f.where() + "match.");
    core::Match match;
    match.correction_id = m.integer<std::uint64_t>("correction_id");
    match.similarity = m.number("similarity");
    match.choice = m.choice("choice", r.point, config);
    r.match = match;
  }
  r.tau = f.number("tau");
  r.would_reuse = f.flag("would_reuse");
  r.mode = f.text("mode");
  for (const auto& slot : f.at("offered_slots")) {
    if (!slot.is_number_integer()) throw std::invalid_argument(f.where() + "offered_slots");
    r.offered_slots.push_back(slot.get<int>());
  }
  r.received_ns = f.integer<std::uint64_t>("received_ns");
  return r;
}

Answer answer_from(const Fields& f, const core::DecisionConfig& config) {
  Answer a;
  a.robot = f.integer<std::uint32_t>("robot");
  a.request_id = f.integer<std::uint64_t>("request_id");
  a.point = f.point();
  const std::string verdict = f.text("verdict");
  if (verdict != "approve" && verdict != "revise") {
    throw std::invalid_argument(f.where() + "verdict: must be approve or revise, got '" + verdict +
                                "'");
  }
  a.revise = verdict == "revise";
  a.choice = f.choice("choice", a.point, config);
  a.teacher = f.text("teacher");
  a.answered_ns = f.integer<std::uint64_t>("answered_ns");
  a.taken_s = f.number("taken_s");
  a.why = f.has("why") ? f.text("why") : std::string();
  return a;
}

Truth truth_from(const Fields& f) {
  Truth t;
  t.robot = f.integer<std::uint32_t>("robot");
  t.request_id = f.integer<std::uint64_t>("request_id");
  t.scenario = f.text("scenario");
  const auto& attacker = f.at("attacker");
  const auto& ball = f.at("ball");
  if (!attacker.is_array() || attacker.size() != 3 || !ball.is_array() || ball.size() != 2) {
    throw std::invalid_argument(f.where() + "attacker [x, y, heading] and ball [x, y]");
  }
  t.attacker_x = attacker[0].get<double>();
  t.attacker_y = attacker[1].get<double>();
  t.attacker_heading = attacker[2].get<double>();
  t.ball_x = ball[0].get<double>();
  t.ball_y = ball[1].get<double>();
  for (const auto& d : f.at("defenders")) {
    if (!d.is_array() || d.size() != 2) throw std::invalid_argument(f.where() + "defenders");
    t.defender_x.push_back(d[0].get<double>());
    t.defender_y.push_back(d[1].get<double>());
  }
  t.elapsed_s = f.number("elapsed_s");
  t.time_limit_s = f.number("time_limit_s");
  t.seed = f.integer<std::uint64_t>("seed");
  return t;
}

Trial trial_from(const Fields& f) {
  Trial t;
  t.robot = f.integer<std::uint32_t>("robot");
  t.trial = f.integer<std::uint32_t>("trial");
  t.scenario = f.text("scenario");
  t.outcome = f.text("outcome");
  t.time_s = f.number("time_s");
  t.fouls = f.integer<std::uint32_t>("fouls");
  return t;
}

void check_header(const Fields& f) {
  if (f.text("format") != kSessionFormat) {
    throw std::invalid_argument(f.where() + "format: must be \"" + kSessionFormat + "\"");
  }
  if (f.integer<int>("version") != kSessionVersion) {
    throw std::invalid_argument(f.where() + "version: this program reads version " +
                                std::to_string(kSessionVersion));
  }
}

// One line into `out`; throws std::invalid_argument naming the line and field.
void read_line(const json& record, const std::string& where, const core::DecisionConfig& config,
               Session& out) {
  if (!record.is_object()) throw std::invalid_argument(where + "not a JSON object");
  const Fields f(record, where);
  const std::string type = f.text("type");
  if (out.header.is_null() && type != "header") {
    throw std::invalid_argument(where + "the first record must be the header");
  }
  if (type == "header") {
    if (!out.header.is_null()) throw std::invalid_argument(where + "a second header");
    check_header(f);
    out.header = record;
  } else if (type == "request") {
    out.requests.push_back(request_from(f, config));
  } else if (type == "answer") {
    out.answers.push_back(answer_from(f, config));
  } else if (type == "truth") {
    out.truths.push_back(truth_from(f));
  } else if (type == "trial") {
    out.trials.push_back(trial_from(f));
  } else if (type != "end") {
    throw std::invalid_argument(where + "type: unknown record type '" + type + "'");
  }
}

}  // namespace

json request_to_json(const Request& r) {
  json match = nullptr;
  if (r.match) {
    match = {{"correction_id", r.match->correction_id},
             {"similarity", r.match->similarity},
             {"choice", choice_json(r.point, r.match->choice)}};
  }
  return json{{"type", "request"},
              {"robot", r.robot},
              {"request_id", r.request_id},
              {"trial", r.trial},
              {"sim_time_s", r.sim_time_s},
              {"session_time_s", r.session_time_s},
              {"point", std::string(core::to_string(r.point))},
              {"state", formats::state_to_json(r.state)},
              {"proposal", choice_json(r.point, r.proposal)},
              {"reason", r.reason},
              {"match", match},
              {"tau", r.tau},
              {"would_reuse", r.would_reuse},
              {"mode", r.mode},
              {"offered_slots", r.offered_slots},
              {"received_ns", r.received_ns}};
}

json answer_to_json(const Answer& a) {
  return json{{"type", "answer"},
              {"robot", a.robot},
              {"request_id", a.request_id},
              {"point", std::string(core::to_string(a.point))},
              {"verdict", a.revise ? "revise" : "approve"},
              {"choice", choice_json(a.point, a.choice)},
              {"teacher", a.teacher},
              {"answered_ns", a.answered_ns},
              {"taken_s", a.taken_s},
              {"why", a.why}};
}

Result<std::unique_ptr<Writer>> Writer::open(const std::string& path, const std::string& teacher,
                                             const std::string& program,
                                             const core::DecisionConfig& config) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) return Error{path + ": cannot open the session file for writing"};
  std::unique_ptr<Writer> writer(new Writer(path, std::move(out)));
  writer->line(json{{"type", "header"},
                    {"format", kSessionFormat},
                    {"version", kSessionVersion},
                    {"teacher", teacher},
                    {"program", program},
                    {"tau", config.tau},
                    {"slot_count", config.slot_count}});
  if (writer->failed()) return Error{path + ": cannot write the session file"};
  return writer;
}

void Writer::line(const json& record) {
  std::lock_guard lock(mutex_);
  out_ << record.dump() << '\n';
  out_.flush();
}

bool Writer::failed() const {
  std::lock_guard lock(mutex_);
  return !out_;
}

void Writer::request(const Request& r) {
  line(request_to_json(r));
  std::lock_guard lock(mutex_);
  ++requests_;
}

void Writer::answer(const Answer& a) {
  line(answer_to_json(a));
  std::lock_guard lock(mutex_);
  ++answers_;
  if (a.revise) ++revisions_;
}

void Writer::truth(const Truth& t) {
  line(truth_to_json(t));
  std::lock_guard lock(mutex_);
  ++truths_;
}

void Writer::trial(const Trial& t) {
  line(trial_to_json(t));
  std::lock_guard lock(mutex_);
  ++trials_;
}

void Writer::close() {
  json end;
  {
    std::lock_guard lock(mutex_);
    end = json{{"type", "end"},           {"requests", requests_}, {"answers", answers_},
               {"revisions", revisions_}, {"truths", truths_},     {"trials", trials_}};
  }
  line(end);
}

const Request* Session::request_of(const Answer& answer) const {
  for (auto it = requests.rbegin(); it != requests.rend(); ++it) {
    if (it->robot == answer.robot && it->request_id == answer.request_id) return &*it;
  }
  return nullptr;
}

Result<Session> read(const std::string& path, const core::DecisionConfig& config) {
  auto text = formats::read_input_file(path, formats::kCorrectionsFileLimits);
  if (!text) return text.error();
  Session out;
  std::istringstream lines(text.value());
  std::size_t number = 0;
  for (std::string line; std::getline(lines, line);) {
    ++number;
    if (line.empty()) continue;
    auto record = formats::parse_json_text(line, path, formats::kSmallFileLimits, number);
    if (!record) return record.error();
    try {
      read_line(record.value(), path + ":" + std::to_string(number) + ": ", config, out);
    } catch (const std::exception& error) {
      return Error{error.what()};
    }
  }
  if (out.header.is_null()) return Error{path + ": no session header (an empty file?)"};
  for (const auto& a : out.answers) {
    if (out.request_of(a) == nullptr) {
      return Error{path + ": an answer to R" + std::to_string(a.robot) + " #" +
                   std::to_string(a.request_id) + " whose request is not in the file"};
    }
  }
  return out;
}

namespace {

// The answers that revised (`revise`), approved (!`revise`), or both (nullopt).
std::vector<core::Correction> answers_of_kind(const Session& session, std::optional<bool> revise) {
  std::vector<core::Correction> out;
  for (const auto& a : session.answers) {
    if (revise && a.revise != *revise) continue;
    const Request* r = session.request_of(a);
    core::Correction c;
    c.id = out.size() + 1;
    c.point = a.point;
    c.state = r->state;
    c.state.robot_id = a.robot;
    c.choice = a.choice;
    c.author_robot = a.robot;
    c.teacher = a.teacher;
    c.kind = a.revise ? core::CorrectionKind::kCorrection : core::CorrectionKind::kApproval;
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

std::vector<core::Correction> corrections_taught(const Session& session) {
  return answers_of_kind(session, true);
}

std::vector<core::Correction> approvals_given(const Session& session) {
  return answers_of_kind(session, false);
}

std::vector<core::Correction> answers_as_stored(const Session& session) {
  return answers_of_kind(session, std::nullopt);
}

}  // namespace cdemo::session
