#include "cdemo/agent/agent_app.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <thread>

#include "cdemo/agent/report.hpp"
#include "cdemo/agent/trial_runner.hpp"
#include "cdemo/dds/identity.hpp"
#include "cdemo/formats/config_files.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "cdemo/plot/trajectory_plot.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/teacher_link/robot_status_publisher.hpp"
#include "cdemo/teacher_link/teacher_decision_maker.hpp"
#include "cdemo/util/output_file.hpp"
#include "cdemo/util/program.hpp"
#include "cdemo/util/progress.hpp"
#include "cdemo/util/signals.hpp"
#include "trace_writer.hpp"
#include "trial_result_publisher.hpp"
#include "world_truth_publisher.hpp"

namespace cdemo::agent {
namespace {

using namespace std::chrono_literals;

// Publishes the simulator's ground truth for the oracle teacher just before each
// decision, then asks the real decision maker.
class TruthPublishingDecisionMaker : public behavior::DecisionMaker {
 public:
  TruthPublishingDecisionMaker(behavior::DecisionMaker& inner, WorldTruthPublisher& publisher,
                               const TrialRunner*& runner)
      : inner_(inner), publisher_(publisher), runner_(runner) {}

  core::Decision decide(const behavior::DecisionContext& context) override {
    if (runner_ != nullptr && runner_->current_world() != nullptr) {
      if (auto sent = publisher_.publish(context.robot_id, context.request_id,
                                         *runner_->current_world(), runner_->scenario().name,
                                         runner_->current_time_limit_s(), runner_->current_seed());
          !sent) {
        spdlog::warn("world truth not published: {}", sent.error().message);
      }
    }
    return inner_.decide(context);
  }
  void on_trial_end(std::uint32_t trial) override { inner_.on_trial_end(trial); }
  void on_foul(std::uint32_t trial) override { inner_.on_foul(trial); }

 private:
  behavior::DecisionMaker& inner_;
  WorldTruthPublisher& publisher_;
  const TrialRunner*& runner_;
};

std::string default_plot_path(const AgentOptions& o, const std::string& scenario) {
  std::string mode(to_string(o.mode));
  for (auto& c : mode) {
    if (c == '+') c = '_';
  }
  // The scenario's name comes from its file: made safe for a file name (issue 26).
  return "results/" + util::safe_file_name(scenario) + "_" + mode + "_robot" +
         std::to_string(o.robot_id) + ".png";
}

std::uint64_t make_nonce() {
  // High 32 bits of a request id: differ between two runs of one robot id.
  std::random_device device;
  const std::uint64_t high = (static_cast<std::uint64_t>(device()) & 0x7FFFFFFFULL) | 1ULL;
  return high << 32;
}

}  // namespace

std::string_view to_string(AgentMode mode) {
  switch (mode) {
    case AgentMode::kHandCoded:
      return "ha";
    case AgentMode::kCorrected:
      return "ha+cd";
    case AgentMode::kDemo:
      return "demo";
    case AgentMode::kAsk:
      return "ask";
  }
  return "unknown";
}

std::optional<AgentMode> parse_agent_mode(std::string_view text) {
  for (auto mode :
       {AgentMode::kHandCoded, AgentMode::kCorrected, AgentMode::kDemo, AgentMode::kAsk}) {
    if (text == to_string(mode)) return mode;
  }
  return std::nullopt;
}

bool asks_teacher(AgentMode mode) { return mode == AgentMode::kDemo || mode == AgentMode::kAsk; }

std::string default_outbox_path(const AgentOptions& o) {
  if (o.no_outbox) return "";
  namespace fs = std::filesystem;
  const std::string robot = "robot" + std::to_string(o.robot_id);
  if (!o.cache_path.empty()) {
    return (fs::path(o.cache_path).parent_path() / (robot + "_outbox.jsonl")).string();
  }
  const std::string name = robot + "_d" + std::to_string(o.dds.domain_id) + "_outbox.jsonl";
  fs::path folder;
  if (const char* state = std::getenv("STATE_DIRECTORY"); state != nullptr && *state != '\0') {
    const std::string first(state);
    folder = first.substr(0, first.find(':'));  // systemd lists several with ':'
  } else if (const char* xdg = std::getenv("XDG_STATE_HOME"); xdg != nullptr && *xdg == '/') {
    folder = fs::path(xdg) / "cdemo";
  } else if (const char* home = std::getenv("HOME"); home != nullptr && *home == '/') {
    folder = fs::path(home) / ".local" / "state" / "cdemo";
  } else {
    return "";
  }
  return (folder / name).string();
}

void AgentOptions::validate() const {
  if (scenario_path.empty()) throw std::invalid_argument("--scenario is required");
  if (trials == 0) throw std::invalid_argument("--trials must be at least 1");
  if (robot_id == 0) throw std::invalid_argument("--robot-id must be positive");
  if (deadline_ms <= 0) throw std::invalid_argument("--deadline-ms must be positive");
  if (!std::isfinite(time_budget_s) || time_budget_s < 0.0) {
    throw std::invalid_argument("--time-budget-s must be a non-negative number of seconds");
  }
  if (!std::isfinite(min_trial_s) || min_trial_s <= 0.0) {
    throw std::invalid_argument("--min-trial-s must be positive seconds");
  }
  if (wait_store_ms < 0 || wait_teacher_ms < 0) {
    throw std::invalid_argument("--wait-store-ms and --wait-teacher-ms must not be negative");
  }
  if (mode != AgentMode::kCorrected && !corrections_path.empty()) {
    throw std::invalid_argument("--corrections is for --mode ha+cd only");
  }
  if (mode != AgentMode::kCorrected && !approvals_path.empty()) {
    throw std::invalid_argument("--approvals is for --mode ha+cd only");
  }
  if (mode != AgentMode::kCorrected && approval_veto) {
    throw std::invalid_argument("--approval-veto is for --mode ha+cd only");
  }
  if (approval_veto && !approvals_path.empty()) {
    throw std::invalid_argument(
        "--approval-veto takes the store's approvals (or --corrections's), --approvals FILE "
        "takes that file's: give one of them");
  }
  // Output files are checked before the trials run, not found unwritable at the end.
  util::check_writable("--results", results_path);
  util::check_writable("--decisions", decisions_path);
  util::check_writable("--trace", trace_path);
  if (trace_keep != "all" && trace_keep != "failed") {
    throw std::invalid_argument("--trace-keep must be all or failed, got '" + trace_keep + "'");
  }
  if (!no_plot) util::check_writable("--plot", plot_path);
  util::check_writable("--cache", cache_path);
  dds::validate(dds);
}

bool AgentOptions::needs_dds() const {
  return asks_teacher(mode) || (mode == AgentMode::kCorrected && corrections_path.empty());
}

namespace {

// Everything a run owns. Members are declared in the order they are built, so they go
// in reverse: whatever uses a DDS entity goes before it, the participant last.
struct AgentParts {
  std::unique_ptr<dds::Participant> participant;
  // The status the step hook publishes, kept to say "finished" at the end.
  std::shared_ptr<teacher_link::RobotStatusInfo> last_status;
  std::unique_ptr<store_client::StoreStatusMonitor> store_status;
  std::unique_ptr<store_client::LiveCorrectionSet> live_set;
  std::unique_ptr<store_client::StoreClient> store;
  std::unique_ptr<teacher_link::RobotStatusPublisher> status_publisher;
  std::unique_ptr<TrialResultPublisher> result_publisher;
  std::unique_ptr<WorldTruthPublisher> truth_publisher;
  std::shared_ptr<const core::CorrectionLookup> lookup;
  std::shared_ptr<core::CorrectionDatabase> offline;
  std::shared_ptr<core::ApprovalDatabase> offline_approvals;
  std::shared_ptr<const core::ApprovalLookup> approvals;  // null: the paper's rule
  std::unique_ptr<behavior::DecisionMaker> decisions;
  const TrialRunner* runner = nullptr;  // for the truth publisher, set once it exists
  double session_offset_s = 0.0;        // simulated time of the trials before this one
  std::unique_ptr<behavior::DecisionMaker> truth_wrapper;
  teacher_link::TeacherDecisionMaker* teacher = nullptr;  // owned by `decisions`
};

// The participant, the status and result publishers, and the live correction set
// caught up with the store (or its cache, when the store does not answer).
void connect(const AgentOptions& options, const core::DecisionConfig& decision, AgentParts& parts) {
  if (options.needs_dds() || options.publish_results) {
    parts.participant = std::make_unique<dds::Participant>(
        options.dds, "robot_agent_" + std::to_string(options.robot_id));
    parts.status_publisher =
        std::make_unique<teacher_link::RobotStatusPublisher>(*parts.participant);
    // A robot that asks a teacher tells the stations how its trials end.
    const bool asks = options.mode == AgentMode::kDemo || options.mode == AgentMode::kAsk;
    if (options.publish_results || asks) {
      parts.result_publisher = std::make_unique<TrialResultPublisher>(*parts.participant);
    }
  }
  if (!options.needs_dds()) return;
  parts.store_status = std::make_unique<store_client::StoreStatusMonitor>(*parts.participant);
  // A random reply address; the live set's incarnation tells its replies apart.
  parts.live_set = std::make_unique<store_client::LiveCorrectionSet>(
      *parts.participant, dds::random_client_id(), decision, options.cache_path);
  auto* live_set = parts.live_set.get();
  parts.lookup = std::shared_ptr<const core::CorrectionLookup>(live_set, [](auto*) {});
  if (options.wait_store_ms > 0) {
    const auto wait = std::chrono::milliseconds(options.wait_store_ms);
    if (parts.store_status->wait_reachable(wait)) {
      const auto target = parts.store_status->revision();
      if (!live_set->wait_for_revision(target, wait)) {
        spdlog::warn("live set at revision {} after {} ms, store is at {}", live_set->revision(),
                     options.wait_store_ms, target);
      }
    } else {
      spdlog::warn(
          "no corrections store reachable after {} ms; working from the cache "
          "(revision {}, {} corrections)",
          options.wait_store_ms, live_set->revision(), live_set->size());
    }
  }
  spdlog::info("correction set at revision {}: {} action, {} direction corrections ({} approvals)",
               live_set->revision(), live_set->size(core::DecisionPoint::kAction),
               live_set->size(core::DecisionPoint::kDribbleDirection), live_set->approval_count());
}

// ha+cd from a corrections file instead of the store; false (logged) on a file that
// cannot be read at all. A bad entry is left out with a warning: the good ones still
// help, and the robot must not lose them over one.
bool load_offline_corrections(const AgentOptions& options, const core::DecisionConfig& decision,
                              AgentParts& parts) {
  auto file = formats::read_corrections_file(options.corrections_path, decision,
                                             formats::BadEntries::kSkip);
  if (!file) {
    spdlog::error("{}", file.error().message);
    return false;
  }
  for (const auto& skipped : file.value().skipped) spdlog::warn("entry left out: {}", skipped);
  // Each database keeps its own kind: the file's approvals are never corrections.
  parts.offline = std::make_shared<core::CorrectionDatabase>(decision);
  parts.offline_approvals = std::make_shared<core::ApprovalDatabase>(decision);
  for (const auto& c : file.value().corrections) {
    auto applied = parts.offline->apply(c);
    if (applied) applied = parts.offline_approvals->apply(c);
    if (!applied) {
      spdlog::warn("{}: {} {} left out: {}", options.corrections_path, core::to_string(c.kind),
                   c.id, applied.error().message);
    }
  }
  parts.lookup = parts.offline;
  spdlog::info("{}: {} live corrections, {} approvals", options.corrections_path,
               parts.offline->size(), parts.offline_approvals->size());
  return true;
}

// Waits for a teacher station, and for its world-truth reader too: a station matches
// the requests first, and a truth written before its reader matched is lost (the
// oracle then approves that decision for want of it; under load a whole short demo
// once went by so, with no correction).
void wait_for_teacher(const AgentOptions& options,
                      const teacher_link::TeacherDecisionMaker& teacher,
                      const WorldTruthPublisher& truths) {
  if (options.wait_teacher_ms <= 0) return;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(options.wait_teacher_ms);
  const auto ready = [&] { return teacher.teachers_matched() > 0 && truths.matched() > 0; };
  while (!ready() && std::chrono::steady_clock::now() < deadline &&
         !util::StopSignal::requested()) {
    std::this_thread::sleep_for(10ms);
  }
  if (teacher.teachers_matched() == 0) {
    spdlog::warn("no teacher station after {} ms; decisions will fall back at each deadline",
                 options.wait_teacher_ms);
  } else if (truths.matched() == 0) {
    spdlog::warn("no teacher station reads the world truth after {} ms", options.wait_teacher_ms);
  }
}

// demo and ask: the teacher in the loop, corrections submitted to the store.
bool make_teacher_decisions(const AgentOptions& options, const core::DecisionConfig& decision,
                            AgentParts& parts) {
  const auto mode = options.mode == AgentMode::kDemo ? teacher_link::TeacherMode::kDemo
                                                     : teacher_link::TeacherMode::kAsk;
  auto demo_fallback = teacher_link::parse_deadline_fallback(options.demo_fallback);
  auto ask_fallback = teacher_link::parse_deadline_fallback(options.ask_fallback);
  if (!demo_fallback || !ask_fallback) {
    spdlog::error("--demo-fallback/--ask-fallback: {}",
                  (!demo_fallback ? demo_fallback.error() : ask_fallback.error()).message);
    return false;
  }
  teacher_link::TeacherLinkConfig link;
  link.deadline = std::chrono::milliseconds(options.deadline_ms);
  link.demo_fallback = demo_fallback.value();
  link.ask_fallback = ask_fallback.value();
  link.ask_band = options.ask_band;
  store_client::ClientOptions client_options;
  client_options.outbox_path = options.outbox_path;
  parts.store = std::make_unique<store_client::StoreClient>(
      *parts.participant, dds::random_client_id(), decision, client_options);
  auto* store = parts.store.get();
  const auto robot_id = options.robot_id;
  auto maker = std::make_unique<teacher_link::TeacherDecisionMaker>(
      *parts.participant, options.robot_id, mode, decision, link, parts.lookup,
      [store, robot_id](const core::Correction& c) {
        store->add_async(c.point, c.state, c.choice, robot_id, c.teacher, c.kind);
      });
  maker->set_session_clock([&parts] {
    teacher_link::SessionTime at;
    if (parts.runner != nullptr && parts.runner->current_world() != nullptr) {
      at.trial = parts.runner->current_trial();
      at.sim_time_s = parts.runner->current_world()->time_s;
    }
    at.session_time_s = parts.session_offset_s + at.sim_time_s;
    return at;
  });
  if (options.await_store) {
    maker->set_after_revision([store, robot_id] {
      // Bounded: a store that does not answer costs the order, not the session (the
      // revision stays queued, and in the outbox with --outbox).
      if (!store->wait_idle(60s)) {
        spdlog::error(
            "robot {}: the store did not acknowledge a revision within 60 s; the "
            "corrections' order may now differ from the teacher's",
            robot_id);
      }
    });
  }
  if (options.await_store && mode == teacher_link::TeacherMode::kAsk && parts.live_set) {
    // Ask mode decides alone from its set until it next asks: after each answer the set
    // must hold every correction given so far, whoever was given it, or what it does
    // alone would depend on how fast DDS delivered them (docs/algorithms.md,
    // "Reproducible by construction").
    auto* live_set = parts.live_set.get();
    maker->set_after_answer([live_set, robot_id] {
      if (!live_set->sync_with_store(60s)) {
        spdlog::error(
            "robot {}: the correction set did not catch up with the store within 60 s; "
            "what it decides alone may now differ from a rerun",
            robot_id);
      }
    });
  }
  parts.teacher = maker.get();
  parts.decisions = std::move(maker);
  return true;
}

// ha and ha+cd: corrections an earlier run of this robot left in its outbox are
// delivered too (issue 26: they were resubmitted only in demo/ask; the same robot
// restarted in ha+cd delivered 0 of 8 and said nothing).
void deliver_outbox(const AgentOptions& options, const core::DecisionConfig& decision,
                    AgentParts& parts) {
  if (parts.store || options.outbox_path.empty()) return;
  auto pending = store_client::Outbox::count_pending(options.outbox_path, decision);
  if (!pending) {
    spdlog::error("{}", pending.error().message);
    return;
  }
  if (pending.value() == 0) return;
  spdlog::info("outbox {}: {} corrections of an earlier run; delivering them to the store",
               options.outbox_path, pending.value());
  if (!parts.participant) {
    parts.participant = std::make_unique<dds::Participant>(
        options.dds, "robot_agent_" + std::to_string(options.robot_id));
  }
  store_client::ClientOptions client_options;
  client_options.outbox_path = options.outbox_path;
  parts.store = std::make_unique<store_client::StoreClient>(
      *parts.participant, dds::random_client_id(), decision, client_options);
}

// --approvals: the teacher's approvals for the approval veto; false (logged) on a file
// that cannot be read at all (a bad entry is left out with a warning).
bool load_approvals(const AgentOptions& options, const core::DecisionConfig& decision,
                    AgentParts& parts) {
  if (options.approval_veto) {
    if (parts.offline_approvals) {
      parts.approvals = parts.offline_approvals;
    } else if (parts.live_set) {
      // Non-owning: the live set outlives the decision maker (AgentParts' order).
      parts.approvals =
          std::shared_ptr<const core::ApprovalLookup>(&parts.live_set->approvals(), [](auto*) {});
      spdlog::info("approval veto with the store's approvals: {} at revision {}",
                   parts.live_set->approval_count(), parts.live_set->revision());
    }
    return true;
  }
  if (options.approvals_path.empty()) return true;
  auto file =
      formats::read_corrections_file(options.approvals_path, decision, formats::BadEntries::kSkip);
  if (!file) {
    spdlog::error("--approvals: {}", file.error().message);
    return false;
  }
  for (const auto& skipped : file.value().skipped) spdlog::warn("approval left out: {}", skipped);
  // Every entry of this file is an approval, whatever kind it says (the session's
  // approvals are written as plain entries, docs/formats.md).
  auto approvals = std::make_shared<core::ApprovalDatabase>(decision);
  for (auto a : file.value().corrections) {
    a.kind = core::CorrectionKind::kApproval;
    if (auto applied = approvals->apply(a); !applied) {
      spdlog::warn("{}: approval {} left out: {}", options.approvals_path, a.id,
                   applied.error().message);
    }
  }
  spdlog::info("{}: {} approvals (approval veto)", options.approvals_path, approvals->size());
  parts.approvals = approvals;
  return true;
}

// The decision maker of the mode, wrapped to publish the world truth for a teacher.
// Returns what decisions go through, or null (logged) when it cannot be built.
behavior::DecisionMaker* make_decisions(const AgentOptions& options,
                                        const core::DecisionConfig& decision, AgentParts& parts) {
  if (options.mode == AgentMode::kHandCoded) {
    parts.decisions = std::make_unique<behavior::HandCodedDecisionMaker>(decision);
  } else if (options.mode == AgentMode::kCorrected) {
    if (!options.corrections_path.empty() && !load_offline_corrections(options, decision, parts)) {
      return nullptr;
    }
    if (!load_approvals(options, decision, parts)) return nullptr;
    parts.decisions =
        std::make_unique<behavior::CorrectedDecisionMaker>(decision, parts.lookup, parts.approvals);
  } else if (!make_teacher_decisions(options, decision, parts)) {
    return nullptr;
  }
  if (!parts.participant || parts.teacher == nullptr) return parts.decisions.get();
  parts.truth_publisher = std::make_unique<WorldTruthPublisher>(*parts.participant);
  wait_for_teacher(options, *parts.teacher, *parts.truth_publisher);
  parts.truth_wrapper = std::make_unique<TruthPublishingDecisionMaker>(
      *parts.decisions, *parts.truth_publisher, parts.runner);
  return parts.truth_wrapper.get();
}

// The robot's status for teacher stations, after every FSM step.
TrialRunner::StepHook status_hook(const AgentOptions& options, AgentParts& parts) {
  auto status = std::make_shared<teacher_link::RobotStatusInfo>();
  status->robot_id = options.robot_id;
  status->mode = std::string(to_string(options.mode));
  parts.last_status = status;
  return [status, &parts](const behavior::DribblingFsm& fsm, const sim::WorldState&) {
    if (!parts.status_publisher) return;
    status->fsm_state = std::string(behavior::to_string(fsm.state()));
    if (fsm.pose_estimate()) {
      const sim::Pose2 pose = *fsm.pose_estimate();
      status->pose = pose;
      // What the robot believes: its ball estimate (robot frame) placed with its
      // pose estimate of the last scan.
      status->ball_seen = fsm.ball_estimate().has_value();
      if (fsm.ball_estimate())
        status->ball = geometry::to_parent(pose, fsm.ball_estimate()->position);
    }
    status->trial = fsm.trial();
    if (parts.runner != nullptr) {
      status->trial_fouls = static_cast<std::uint32_t>(parts.runner->current_fouls());
    }
    if (!fsm.decisions().empty()) {
      teacher_link::record_decision(*status, fsm.decisions().back().decision);
    }
    if (parts.live_set) {
      status->corrections_revision = parts.live_set->revision();
      status->live_corrections = static_cast<std::uint32_t>(parts.live_set->size());
    }
    if (parts.teacher != nullptr) {
      status->deadline_misses = static_cast<std::uint32_t>(parts.teacher->stats().deadline_misses);
    }
    if (parts.store)
      status->pending_corrections = static_cast<std::uint32_t>(parts.store->pending());
    if (parts.store_status) status->store_reachable = parts.store_status->reachable();
    if (auto sent = parts.status_publisher->publish(*status); !sent) {
      spdlog::debug("status not published: {}", sent.error().message);
    }
  };
}

// The run's tallies in the status, for stations that start late or again (issue 27).
void count_in_status(AgentParts& parts, const TrialRecord& record) {
  if (!parts.last_status) return;
  auto& status = *parts.last_status;
  ++status.trials_ended;
  if (record.outcome == sim::Outcome::kGoal) ++status.goals;
  status.fouls += static_cast<std::uint32_t>(record.fouls);
  status.trial_fouls = 0;
  status.last_outcome = std::string(sim::to_string(record.outcome));
  status.last_time_s = static_cast<float>(record.time_s);
}

void write_decisions(util::OutputFile& out, const TrialRecord& record) {
  if (!out.is_open()) return;
  std::string text;
  for (const auto& d : record.decision_log) {
    auto line = formats::state_to_json(d.state);
    line["point"] = std::string(core::to_string(d.decision.point));
    line["context"] = {{"trial", record.trial},
                       {"request_id", d.request_id},
                       {"sim_time_s", d.sim_time_s},
                       {"decision", formats::decision_to_json(d.decision)}};
    text += line.dump() + "\n";
  }
  if (auto written = out.write(text); !written) {
    throw std::runtime_error("--decisions: " + written.error().message);
  }
}

// The trials, until --trials ran, the time budget is spent or a signal came.
std::vector<TrialRecord> run_trials(const AgentOptions& options, const std::string& name,
                                    TrialRunner& runner, AgentParts& parts,
                                    util::OutputFile& decisions_out, TraceWriter* trace) {
  const auto status = status_hook(options, parts);
  const TrialRunner::StepHook publish_status = [&status, trace](const behavior::DribblingFsm& fsm,
                                                                const sim::WorldState& world) {
    status(fsm, world);
    if (trace != nullptr) trace->on_step(fsm, world);
  };
  std::vector<TrialRecord> records;
  const std::string mode(to_string(options.mode));
  util::Progress progress(name + " " + mode, options.trials, options.progress);
  const bool budgeted = options.time_budget_s > 0.0;
  double budget_used_s = 0.0;
  for (std::uint32_t i = 0; i < options.trials && !util::StopSignal::requested(); ++i) {
    const double remaining_s = options.time_budget_s - budget_used_s;
    if (budgeted && remaining_s < options.min_trial_s) {
      spdlog::info("robot {}: time budget of {} spent after {} trials", options.robot_id,
                   util::format_minutes(options.time_budget_s), records.size());
      break;
    }
    auto record = runner.run_trial(
        options.first_trial + i, publish_status, [] { return util::StopSignal::requested(); },
        budgeted ? remaining_s : 0.0);
    budget_used_s += record.time_s;
    parts.session_offset_s = budget_used_s;
    spdlog::debug("trial {}: {} in {} ({} decisions, {:.2f} s wall)", record.trial + 1,
                  sim::to_string(record.outcome), util::format_minutes(record.time_s),
                  record.decisions, record.wall_s);
    if (util::StopSignal::requested() && record.outcome == sim::Outcome::kNone) break;
    write_decisions(decisions_out, record);
    if (trace != nullptr) {
      if (auto written = trace->end_trial(record, name, mode); !written) {
        throw std::runtime_error(written.error().message);
      }
    }
    if (parts.result_publisher &&
        !parts.result_publisher->publish(options.robot_id, mode, name, record)) {
      spdlog::warn("trial {} result not published", record.trial + 1);
    }
    count_in_status(parts, record);
    // Long runs keep only what the results need: the picture draws the first trials.
    record.decision_log.clear();
    if (records.size() >= options.plot_trials) record.trajectory.clear();
    records.push_back(std::move(record));
    progress.advance();
  }
  progress.finish();
  return records;
}

void write_plot(const AgentOptions& options, const sim::Scenario& scenario,
                const std::vector<TrialRecord>& records) {
  const std::string path =
      options.plot_path.empty() ? default_plot_path(options, scenario.name) : options.plot_path;
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  plot::PlotInput plot_input;
  plot_input.title = scenario.name + "  " + std::string(to_string(options.mode)) + "  (robot " +
                     std::to_string(options.robot_id) + ")";
  plot_input.defenders = scenario.defenders;
  plot_input.ball_start = scenario.ball;
  plot_input.attacker_start = scenario.attacker;
  for (const auto& r : records) {
    if (plot_input.trials.size() >= options.plot_trials) break;
    plot_input.trials.push_back(
        {r.trajectory, "trial " + std::to_string(r.trial + 1) + ": " + table_cell(r)});
  }
  if (auto written = plot::write_trajectory_png(path, plot_input); !written) {
    spdlog::error("{}", written.error().message);
  } else {
    spdlog::info("trajectories written to {}", path);
  }
}

void write_outputs(const AgentOptions& options, const sim::Scenario& scenario,
                   const std::vector<TrialRecord>& records) {
  const std::string& name = scenario.name;
  const std::string mode(to_string(options.mode));
  if (options.json) {
    std::cout << results_to_json(name, mode, options.robot_id, records).dump(2) << "\n";
  } else {
    std::cout << format_results(name, mode, records);
  }
  std::cout.flush();
  if (!options.results_path.empty()) {
    // Checked up front too (validate); a failure here (disk full) still fails the run.
    if (auto written = util::write_output_file(
            options.results_path,
            results_to_json(name, mode, options.robot_id, records).dump(2) + "\n");
        !written) {
      throw std::runtime_error("--results: " + written.error().message);
    }
  }
  if (!options.no_plot && !records.empty()) write_plot(options, scenario, records);
}

// Corrections (and approvals) given in demo mode must reach the store before we go.
// Stopped by a signal, the robot goes at once when what is pending is on disk (the
// outbox: the next run delivers it) or no store is in sight (waiting cannot deliver it):
// once approvals were submitted too, an approve-all session whose store was away made
// every SIGTERM wait the full 10 s.
void finish(const AgentOptions& options, AgentParts& parts) {
  const bool go_now =
      util::StopSignal::requested() &&
      (!options.outbox_path.empty() || (parts.store_status && !parts.store_status->reachable()));
  if (parts.store && !parts.store->wait_idle(go_now ? 0s : 10s)) {
    if (options.outbox_path.empty()) {
      spdlog::error("{} corrections not yet acknowledged by the store at exit; lost",
                    parts.store->pending());
    } else {
      spdlog::warn("{} corrections not yet acknowledged by the store at exit; kept in {}",
                   parts.store->pending(), options.outbox_path);
    }
  }
  if (parts.teacher != nullptr) parts.teacher->shutdown();
  if (parts.live_set) (void)parts.live_set->flush_cache();
}

}  // namespace

int run_agent(const AgentOptions& given) {
  AgentOptions options = given;
  if (options.outbox_path.empty()) options.outbox_path = default_outbox_path(options);
  if (!options.outbox_path.empty()) {
    std::error_code ec;
    const auto folder = std::filesystem::path(options.outbox_path).parent_path();
    if (!folder.empty()) std::filesystem::create_directories(folder, ec);
    spdlog::debug("outbox {}", options.outbox_path);
  }
  auto scenario = sim::load_scenario(options.scenario_path);
  if (!scenario) {
    spdlog::error("{}", scenario.error().message);
    return 2;
  }
  auto loaded = formats::decision_config_or_default(options.decision_config_path);
  if (!loaded) {
    spdlog::error("{}", loaded.error().message);
    return 2;
  }
  const core::DecisionConfig decision = loaded.value();
  // Written to a temporary file beside the target and renamed over it at the end (a
  // device or FIFO: straight through); never onto a database (util/output_file.hpp).
  util::OutputFile decisions_out;
  if (!options.decisions_path.empty()) {
    if (auto opened = decisions_out.open(options.decisions_path); !opened) {
      spdlog::error("--decisions: {}", opened.error().message);
      return 2;
    }
  }

  std::optional<TraceWriter> trace;
  if (!options.trace_path.empty()) {
    auto opened =
        TraceWriter::open(options.trace_path, parse_trace_keep(options.trace_keep).value());
    if (!opened) {
      spdlog::error("{}", opened.error().message);
      return 2;
    }
    trace.emplace(std::move(opened).value());
  }

  AgentParts parts;
  connect(options, decision, parts);
  behavior::DecisionMaker* active = make_decisions(options, decision, parts);
  if (active == nullptr) return 2;
  deliver_outbox(options, decision, parts);
  RunnerConfig runner_config;
  runner_config.robot_id = options.robot_id;
  runner_config.decision = decision;
  runner_config.request_nonce = make_nonce();
  TrialRunner runner(scenario.value(), runner_config, *active);
  parts.runner = &runner;

  spdlog::info("robot {}: {} trials of {} in mode {}", options.robot_id, options.trials,
               scenario.value().name, to_string(options.mode));
  const auto records = run_trials(options, scenario.value().name, runner, parts, decisions_out,
                                  trace ? &*trace : nullptr);
  const bool interrupted = util::StopSignal::requested();
  if (parts.status_publisher && parts.last_status && !interrupted) {
    // Stations show the robot as finished, not lost, once its lease lapses.
    parts.last_status->fsm_state = "trials_done";
    (void)parts.status_publisher->publish(*parts.last_status);
  }
  if (decisions_out.is_open()) {
    if (auto committed = decisions_out.commit(); !committed) {
      throw std::runtime_error("--decisions: " + committed.error().message);
    }
  }
  if (trace) {
    if (auto committed = trace->commit(); !committed) {
      throw std::runtime_error("--trace: " + committed.error().message);
    }
  }
  write_outputs(options, scenario.value(), records);
  finish(options, parts);
  parts.runner = nullptr;
  if (interrupted) {
    spdlog::warn("stopped by signal {} after {} trials", util::StopSignal::signal_number(),
                 records.size());
    return 130;
  }
  return 0;
}

}  // namespace cdemo::agent
