#include "cdemo/experiment/experiment.hpp"

#include <cdemo/msg/cdemoPubSubTypes.h>
#include <fmt/chrono.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/experiment/build_info.hpp"
#include "cdemo/experiment/tables.hpp"
#include "cdemo/formats/config_files.hpp"
#include "cdemo/formats/input.hpp"
#include "cdemo/sim/scenario.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/util/child_process.hpp"
#include "cdemo/util/output_file.hpp"
#include "cdemo/util/progress.hpp"
#include "cdemo/util/signals.hpp"
#ifdef CDEMO_HAVE_ETCD
#include "cdemo/store/etcd_local_cluster.hpp"
#endif
#include "from_session.hpp"

namespace cdemo::experiment {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using util::ChildProcess;

// Goes into file names: made safe (issue 26).
std::string scenario_name(const std::string& path) {
  return util::safe_file_name(fs::path(path).stem().string());
}

std::string program(const ExperimentOptions& o, const std::string& relative) {
  return (fs::path(o.bin_dir) / relative).string();
}

struct Job {
  std::string label;
  std::string program;
  std::vector<std::string> args;
  std::string results;  // robot results JSON
  std::unique_ptr<ChildProcess> process;
  int exit_status = -1;
};

// Counts trial results arriving over DDS, for the progress display.
class TrialCounter {
 public:
  explicit TrialCounter(dds::Participant& participant)
      : reader_(participant, dds::kTrialResultTopic, dds::kCommandReaderProfile,
                [this](const msg::TrialResult&, const auto&) { ++count_; }) {}
  [[nodiscard]] std::size_t count() const { return count_.load(); }

 private:
  std::atomic<std::size_t> count_{0};
  dds::Reader<msg::TrialResultPubSubType> reader_;
};

// The teacher station ended while robots still wait for it: say so, with its last words.
void report_teacher_exit(ChildProcess& teacher, const std::string& logs) {
  const int status = teacher.wait(0ms);
  std::string said = teacher.stderr_text();
  if (said.size() > 600) said = said.substr(said.size() - 600);
  spdlog::error(
      "the teacher station (pid {}) exited with status {} before the demonstration ended; "
      "stopping the robots{}{}",
      teacher.pid(), status, said.empty() ? "" : ". It said: ", said);
  spdlog::error("its output is in {}/teacher.err (interactive: {}/teacher_station.log)", logs,
                logs);
}

// Runs jobs, at most `parallel` at once, showing progress by trials counted over DDS.
// Returns false if stopped by a signal or a job failed.
bool run_jobs(std::vector<Job>& jobs, int parallel, const std::string& logs,
              const std::string& stage, std::size_t total_trials, const TrialCounter& counter,
              bool progress_on, ChildProcess* teacher = nullptr) {
  util::Progress progress(stage, total_trials, progress_on);
  const std::size_t base = counter.count();
  std::size_t next = 0;
  std::size_t shown = 0;
  bool ok = true;
  auto running = [&] {
    int n = 0;
    for (auto& j : jobs) n += j.process && j.process->running() ? 1 : 0;
    return n;
  };
  while (!util::StopSignal::requested()) {
    while (next < jobs.size() && running() < parallel) {
      auto& j = jobs[next++];
      j.process = std::make_unique<ChildProcess>(j.program, j.args, logs + "/" + j.label);
      spdlog::debug("started {} (pid {})", j.label, j.process->pid());
    }
    const std::size_t done = counter.count() - base;
    if (done > shown) {
      progress.advance(std::min(done, total_trials) - std::min(shown, total_trials));
      shown = done;
    }
    bool all_done = next == jobs.size();
    for (auto& j : jobs) {
      if (!j.process) continue;
      if (j.process->running()) {
        all_done = false;
      } else if (j.exit_status < 0) {
        j.exit_status = j.process->wait(0ms);
        if (j.exit_status != 0) {
          spdlog::error("{} failed with status {}; see {}/{}.err", j.label, j.exit_status, logs,
                        j.label);
          ok = false;
        }
      }
    }
    if (all_done) break;
    if (teacher != nullptr && !teacher->running()) {
      report_teacher_exit(*teacher, logs);
      ok = false;
      break;
    }
    std::this_thread::sleep_for(20ms);
  }
  progress.finish();
  if (util::StopSignal::requested() || !ok) {
    for (auto& j : jobs) {
      if (j.process) j.process->terminate(3s);
    }
    return false;
  }
  return ok;
}

Cell read_cell(const std::string& path, const std::string& label) {
  if (!std::filesystem::exists(path)) {
    throw std::runtime_error(path + ": missing (did the robot fail?)");
  }
  // Bounded like every reader (formats/input.hpp); a robot's results are small.
  auto results = formats::parse_json_file(path, formats::kSmallFileLimits);
  if (!results) throw std::runtime_error(results.error().message);
  return cell_from_results(results.value(), label);
}

// One evaluated configuration: a mode of robot_agent and, beyond the paper, a
// decision config with the extra reuse rules.
struct Configuration {
  std::string label;                    // in the tables
  std::string tag;                      // in file names
  std::string mode;                     // of robot_agent
  std::string decision_config;          // YAML path, "" for the defaults (the paper's rule)
  std::vector<std::string> extra_args;  // of robot_agent
};

std::string session_file(const ExperimentOptions& o, const std::string& results) {
  return o.session_path.empty() ? results + "/session.jsonl" : o.session_path;
}

std::vector<Configuration> configurations(const ExperimentOptions& o, const std::string& results) {
  std::vector<Configuration> out{{"HA", "ha", "ha", o.decision_config, {}},
                                 {"HA+CD", "ha_cd", "ha+cd", o.decision_config, {}}};
  if (o.beyond) {
    const std::string path = results + "/beyond_paper.yaml";
    std::ofstream(path) << beyond_paper_yaml(o.decision_config);
    out.push_back({"HA+CD+FM", "ha_cd_fm", "ha+cd", path, {}});
  }
  if (o.approval_veto) {
    // The store keeps the session's approvals beside its corrections (docs/store.md,
    // "Approvals"); the robots catch them up with the corrections.
    out.push_back({"HA+CD+AV", "ha_cd_av", "ha+cd", o.decision_config, {"--approval-veto"}});
  }
  return out;
}

// One demonstration session with its own store: the paper's demo mode, or ask mode.
struct Teaching {
  std::string mode;               // the demo robots' mode: "demo" or "ask"
  std::string label;              // of its HA+CD cells: "HA+CD", or "HA+CD ask" beside demo's
  std::string tag;                // in file names: "" or "_ask"
  std::string db;                 // SQLite database
  std::string etcd_prefix;        // or etcd key prefix
  std::string session;            // the session file its station writes
  std::uint32_t demo_robot = 11;  // its demo robots' first id
  std::uint32_t eval_robot = 21;  // its evaluation robots' first id
};

std::vector<Teaching> teachings(const ExperimentOptions& o, const std::string& results) {
  const std::string session = session_file(o, results);
  const std::string db = o.data_dir + "/corrections.db";
  if (o.demo_mode != "both") {
    return {{o.demo_mode, "HA+CD", "", db, o.etcd_prefix, session, 11, 21}};
  }
  std::string ask_prefix = o.etcd_prefix;
  while (!ask_prefix.empty() && ask_prefix.back() == '/') ask_prefix.pop_back();
  // Beside the demo prefix, not under it: clearing one must not clear the other.
  ask_prefix += "-ask/";
  // Robot ids after the demo teaching's evaluation robots (21 on, one per case and
  // configuration; room for 8 configurations), so that no two robots share an id or a
  // cache file.
  const auto cases = static_cast<std::uint32_t>(o.cases.size());
  const std::uint32_t ask_demo = 21 + 8 * cases;
  return {{"demo", "HA+CD", "", db, o.etcd_prefix, session, 11, 21},
          {"ask", "HA+CD ask", "_ask", o.data_dir + "/corrections_ask.db", ask_prefix,
           results + "/session_ask.jsonl", ask_demo, ask_demo + cases}};
}

Job robot_job(const ExperimentOptions& o, const std::string& label, const std::string& results,
              std::vector<std::string> args) {
  Job j;
  j.label = label;
  j.program = program(o, "robot_agent/app/robot_agent");
  j.results = results + "/" + label + ".json";
  // Every trial that did not score keeps its step-by-step trace (docs/formats.md, "Trace").
  std::filesystem::create_directories(results + "/traces");
  args.insert(args.end(), {"--results", j.results, "--publish-results", "--no-progress",
                           "--log-level", o.log_level, "--trace",
                           results + "/traces/" + label + ".jsonl", "--trace-keep", "failed"});
  j.args = std::move(args);
  return j;
}

// The demo robots' ids: 11, 12, ... (ask beside demo: after the demo's evaluation
// robots) in the order of --cases.
std::vector<std::uint32_t> demo_robot_ids(const ExperimentOptions& o, const Teaching& teaching) {
  std::vector<std::uint32_t> ids;
  for (std::size_t i = 0; i < o.cases.size(); ++i)
    ids.push_back(teaching.demo_robot + static_cast<std::uint32_t>(i));
  return ids;
}

std::unique_ptr<ChildProcess> start_teacher(const ExperimentOptions& o, const std::string& dom,
                                            const std::string& results, int deadline_ms,
                                            const Teaching& teaching) {
  const std::string logs = results + "/logs";
  const bool person = o.teacher == "tui" || o.teacher == "external";
  std::vector<std::string> args{"--domain",     dom,
                                "--partition",  o.partition,
                                "--teacher-id", person ? o.person_name() : o.teacher,
                                "--session",    teaching.session};
  if (o.canonical_order()) {
    args.emplace_back("--canonical-robots");
    for (const auto id : demo_robot_ids(o, teaching)) args.push_back(std::to_string(id));
  }
  if (o.teacher == "external") {
    std::cout << "Waiting for a teacher station (robots wait up to " << deadline_ms / 1000
              << " s per decision). In another terminal (or over SSH, 80x24 is enough) run:\n  "
              << program(o, "teacher_station/teacher_station") << " --domain " << dom
              << " --partition " << o.partition << " --teacher-id " << o.person_name()
              << " --session " << teaching.session << "\n";
    std::cout.flush();
    return nullptr;
  }
  if (o.teacher == "tui") {
    args.insert(args.end(), {"--log-file", logs + "/teacher_station.log"});
    std::cout << "The teacher station opens now: answer the robots' requests "
                 "(? shows the keys). When the robots are done it shows a summary; q closes "
                 "it and the evaluation starts.\n";
    std::cout.flush();
    ChildProcess::Options terminal;
    terminal.inherit_terminal = true;
    return std::make_unique<ChildProcess>(program(o, "teacher_station/teacher_station"), args,
                                          logs + "/teacher" + teaching.tag, terminal);
  }
  if (!o.decision_config.empty()) args.insert(args.end(), {"--config", o.decision_config});
  args.insert(args.end(), {"--auto", o.teacher, "--log-level", "info"});
  if (o.teacher == "oracle") {
    args.insert(args.end(),
                {"--rollouts", std::to_string(o.oracle_rollouts), "--validation-rollouts",
                 std::to_string(o.oracle_validation_rollouts), "--min-gain-s",
                 fmt::format("{}", o.oracle_min_gain_s), "--max-revisions",
                 std::to_string(o.paper_protocol() ? o.max_corrections : 0), "--oracle-confirm",
                 o.oracle_confirm});
  }
  return std::make_unique<ChildProcess>(program(o, "teacher_station/teacher_station"), args,
                                        logs + "/teacher" + teaching.tag);
}

// The robots are done: the station in this terminal shows its summary (the last outcome
// used to flash by as it was closed 0.2 s later) until the teacher presses q, or Ctrl-C.
void wait_for_teacher_to_close(util::ChildProcess& teacher) {
  while (teacher.running() && !util::StopSignal::requested()) std::this_thread::sleep_for(100ms);
}

struct DemoSummary {
  double simulated_s = 0.0;
  std::size_t trials = 0;
  std::size_t deadline_fallbacks = 0;  // decisions made without the teacher's answer
};

// The demonstration session: one robot per case in the teaching's mode (demo or ask),
// one teacher. Returns false when it did not finish.
bool run_demonstration(const ExperimentOptions& o, const std::string& dom,
                       const std::string& results, const TrialCounter& counter,
                       const Teaching& teaching, DemoSummary& summary, TeachingSummary& taught) {
  const std::string logs = results + "/logs";
  const bool person = o.teacher == "tui" || o.teacher == "external";
  // In the canonical order a robot also waits while the others run to their next
  // request: a deadline must never decide there, or the load would.
  const int scripted_deadline = o.canonical_order() ? 600000 : 5000;
  const int deadline = o.deadline_ms > 0 ? o.deadline_ms : (person ? 120000 : scripted_deadline);
  auto teacher = start_teacher(o, dom, results, deadline, teaching);
  std::vector<Job> demo;
  std::uint32_t robot = teaching.demo_robot;
  const double per_case_s = o.demo_budget_s / static_cast<double>(o.cases.size());
  for (const auto& c : o.cases) {
    const std::string label = teaching.mode + "_" + scenario_name(c);
    std::vector<std::string> args{"--scenario",
                                  c,
                                  "--trials",
                                  std::to_string(o.demo_trials),
                                  "--mode",
                                  teaching.mode,
                                  "--robot-id",
                                  std::to_string(robot++),
                                  "--domain",
                                  dom,
                                  "--partition",
                                  o.partition,
                                  "--deadline-ms",
                                  std::to_string(deadline),
                                  "--wait-teacher-ms",
                                  "20000",
                                  "--plot",
                                  results + "/" + label + ".png"};
    if (o.paper_protocol()) {
      args.insert(args.end(), {"--time-budget-s", fmt::format("{:.1f}", per_case_s)});
    }
    if (!o.decision_config.empty()) args.insert(args.end(), {"--config", o.decision_config});
    if (o.canonical_order()) args.emplace_back("--await-store");
    // The teacher's revisions are on disk before they are executed, so a store that
    // goes away mid-session loses none: the next run with this data folder sends them.
    args.insert(args.end(),
                {"--outbox", o.data_dir + "/robot" + std::to_string(robot - 1) + "_outbox.jsonl"});
    demo.push_back(robot_job(o, label, results, std::move(args)));
  }
  // Demonstrations run side by side, as robots on one field would.
  const bool ok = run_jobs(demo, static_cast<int>(demo.size()), logs,
                           teaching.mode == "ask" ? "ask-mode demonstration" : "demonstration",
                           o.demo_trials * o.cases.size(), counter,
                           o.progress && o.teacher != "tui", teacher.get());
  if (teacher && ok && o.teacher == "tui") wait_for_teacher_to_close(*teacher);
  if (teacher) teacher->terminate(5s);
  if (!ok) return false;
  for (const auto& j : demo) {
    const Cell cell = read_cell(j.results, teaching.mode);
    add_demo_cell(taught, cell);
    for (const auto& t : cell.trials) {
      summary.simulated_s += t.time_s;
      ++summary.trials;
      summary.deadline_fallbacks += t.deadline_fallbacks;
    }
  }
  return true;
}

std::vector<Job> evaluation_jobs(const ExperimentOptions& o, const std::string& dom,
                                 const std::string& results,
                                 const std::vector<Configuration>& configs,
                                 std::uint32_t first_robot) {
  std::vector<Job> eval;
  std::uint32_t robot = first_robot;
  for (const auto& c : o.cases) {
    const auto name = scenario_name(c);
    for (const auto& config : configs) {
      std::vector<std::string> args{
          "--scenario",    c,
          "--trials",      std::to_string(o.eval_trials),
          "--first-trial", std::to_string(o.first_eval_trial),
          "--mode",        config.mode,
          "--robot-id",    std::to_string(robot),
          "--domain",      dom,
          "--partition",   o.partition,
          "--plot",        results + "/" + name + "_" + config.tag + ".png",
          "--plot-trials", "5"};
      if (!config.decision_config.empty()) {
        args.insert(args.end(), {"--config", config.decision_config});
      }
      args.insert(args.end(), config.extra_args.begin(), config.extra_args.end());
      if (config.mode == "ha+cd") {
        // The whole collected set, however loaded the machine: a robot that started
        // on part of it (the default wait is 5 s) would make the table depend on load.
        args.insert(args.end(),
                    {"--cache", o.data_dir + "/robot" + std::to_string(robot) + "_cache.json",
                     "--wait-store-ms", "120000"});
      }
      ++robot;
      eval.push_back(robot_job(o, "eval_" + name + "_" + config.tag, results, std::move(args)));
    }
  }
  return eval;
}

struct Collected {
  std::size_t action = 0;
  std::size_t direction = 0;
  std::uint64_t revision = 0;
};

// Everything needed to run this again: the code, the command, the seeds, the config.
nlohmann::json rerun_json(const ExperimentOptions& o, const std::string& results,
                          const DemoSummary& demo) {
  nlohmann::json scenarios = nlohmann::json::array();
  for (const auto& c : o.cases) {
    auto loaded = sim::load_scenario(c);
    scenarios.push_back({{"file", c},
                         {"name", loaded ? loaded.value().name : scenario_name(c)},
                         {"seed", loaded ? nlohmann::json(loaded.value().seed) : nullptr}});
  }
  core::DecisionConfig decision;
  if (!o.decision_config.empty()) {
    if (auto loaded = formats::load_decision_config(o.decision_config)) decision = loaded.value();
  }
  std::error_code ignored;
  return {{"version", kVersion},
          {"commit", kCommit},
          {"tree_had_uncommitted_changes", kTreeDirty},
          {"command_line", o.command_line},
          {"working_dir", fs::current_path(ignored).string()},
          {"seeds",
           {{"scenarios", scenarios},
            {"demo_trials",
             fmt::format("0 to {} per case", o.demo_trials == 0 ? 0 : o.demo_trials - 1)},
            {"first_eval_trial", o.first_eval_trial},
            {"eval_trials", o.eval_trials},
            {"oracle_seed", 1}}},
          {"options",
           {{"protocol", o.protocol},
            {"demo_budget_s", o.demo_budget_s},
            {"max_corrections", o.max_corrections},
            {"teacher", o.teacher},
            {"rollouts", o.oracle_rollouts},
            {"validation_rollouts", o.oracle_validation_rollouts},
            {"oracle_confirm", o.oracle_confirm},
            {"min_gain_s", o.oracle_min_gain_s},
            {"beyond", o.beyond},
            {"approval_veto", o.approval_veto},
            {"jobs", o.jobs},
            {"answer_order", o.canonical_order() ? "canonical" : "arrival"},
            {"demo_mode", o.demo_mode},
            {"from_session", o.from_session}}},
          {"decision_config_file", o.decision_config},
          {"decision_config", formats::decision_config_to_yaml(decision)},
          {"session", o.from_session.empty() ? session_file(o, results) : o.from_session},
          {"demo_deadline_fallbacks", demo.deadline_fallbacks},
          // A decision that fell back at its deadline was decided by the clock, not the
          // teacher: such a run is not guaranteed to be reproduced.
          {"reproducible_by_construction",
           o.from_session.empty() ? o.canonical_order() && demo.deadline_fallbacks == 0 : true}};
}

void report(const ExperimentOptions& o, const std::string& results, const std::vector<Cell>& cells,
            const DemoSummary& demo, const Collected& collected,
            const std::vector<TeachingSummary>& taught, double wall_s, int domain) {
  std::cout << "\n" << format_table_one(cells, o.table_rows) << "\n";
  std::cout << "Over " << o.eval_trials
            << " trials per cell, 95% intervals; time with failures counted at the\n"
               "trial's limit; verdict against HA (docs/algorithms.md, \"How a result is "
               "judged\"):\n"
            << format_intervals(cells) << "\n";
  std::cout << fmt::format(
      "Demonstration: {} trials, {} of simulated time{}; corrections: {} action, {} dribble "
      "direction, {} in all (the paper: 42 + 21 = 63 in about 30 minutes).\n",
      demo.trials, util::format_minutes(demo.simulated_s),
      o.paper_protocol() ? fmt::format(" (budget {})", util::format_minutes(o.demo_budget_s)) : "",
      collected.action, collected.direction, collected.action + collected.direction);
  if (!taught.empty()) {
    std::cout << "\nWhat each demonstration asked and taught (demo: the robot asks at every "
                 "decision point; ask: only where its stored corrections are not decisive):\n"
              << format_teachings(taught, cells) << "\n";
  }
  std::cout << fmt::format("Wall time {}. Results, pictures and logs: {}\n",
                           util::format_minutes(wall_s), results);
  std::ofstream(results + "/trials.csv") << trials_csv(cells);
  nlohmann::json summary{{"results_dir", results},
                         {"domain", domain},
                         {"protocol", o.protocol},
                         {"demonstration",
                          {{"trials", demo.trials},
                           {"simulated_s", demo.simulated_s},
                           {"budget_s", o.paper_protocol() ? o.demo_budget_s : 0.0}}},
                         {"eval_trials_per_cell", o.eval_trials},
                         {"first_eval_trial", o.first_eval_trial},
                         {"teacher", o.teacher},
                         {"corrections",
                          {{"action", collected.action},
                           {"dribble_direction", collected.direction},
                           {"store_revision", collected.revision}}},
                         {"wall_s", wall_s},
                         {"teachings", teachings_to_json(taught, cells)},
                         {"rerun", rerun_json(o, results, demo)},
                         {"cells", cells_to_json(cells)}};
  std::ofstream(results + "/experiment.json") << summary.dump(2) << "\n";
}

}  // namespace

std::string beyond_paper_yaml(const std::string& decision_config_path) {
  core::DecisionConfig config;
  if (!decision_config_path.empty()) {
    auto loaded = formats::load_decision_config(decision_config_path);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    config = loaded.value();
  }
  // The reuse rule beyond the paper that the main job reports beside it: the same
  // decision config as every other configuration, plus foul memory (it used to be the
  // paper's defaults plus foul memory whatever --config said).
  config.reuse.foul_memory = true;
  return "# The main job's beyond-paper configuration (docs/algorithms.md, \"Beyond the "
         "paper\"):\n# the decision config of --config (" +
         (decision_config_path.empty() ? std::string("the paper's") : decision_config_path) +
         ") plus foul memory.\n" + formats::decision_config_to_yaml(config);
}

std::string ExperimentOptions::person_name() const {
  if (!teacher_name.empty()) return teacher_name;
  const char* user = std::getenv("USER");
  if (user != nullptr && *user != '\0') return user;
  // Said once: the name is on every answer and correction, and "teacher" names no one.
  static std::once_flag warned;
  std::call_once(warned, [] {
    spdlog::warn(
        "$USER is empty: your answers and corrections are signed 'teacher'; "
        "--teacher-name NAME signs them with your name");
  });
  return "teacher";
}

void ExperimentOptions::validate() const {
  if (cases.empty()) throw std::invalid_argument("--cases: at least one scenario");
  for (const auto& c : cases) {
    if (!fs::exists(c)) throw std::invalid_argument("--cases: no such file " + c);
  }
  if (answer_order != "canonical" && answer_order != "arrival") {
    throw std::invalid_argument("--answer-order must be canonical or arrival, got '" +
                                answer_order + "'");
  }
  if (!from_session.empty() && !fs::is_regular_file(from_session)) {
    throw std::invalid_argument("--from-session: no such file " + from_session);
  }
  if (!from_session.empty() && reuse_db) {
    throw std::invalid_argument("--from-session evaluates a fresh database: drop --reuse-db");
  }
  if (protocol != "paper" && protocol != "fixed") {
    throw std::invalid_argument("--protocol must be paper or fixed, got '" + protocol + "'");
  }
  if (!std::isfinite(demo_budget_s) || demo_budget_s <= 0.0) {
    throw std::invalid_argument("--demo-budget-s must be positive seconds");
  }
  if (max_corrections < 0) throw std::invalid_argument("--max-corrections must not be negative");
  if (eval_trials == 0) throw std::invalid_argument("--eval-trials must be at least 1");
  // Trial i of a case has the seed trial_seed(case seed, i): evaluation trials must not
  // replay a demonstrated trial, or HA+CD would be judged on the very trials it was
  // taught on.
  if (first_eval_trial < demo_trials) {
    throw std::invalid_argument(fmt::format(
        "--first-eval-trial {} would reuse demonstration seeds: demonstration trials are 0 to "
        "{} (--demo-trials {}); choose --first-eval-trial >= {}",
        first_eval_trial, demo_trials == 0 ? 0 : demo_trials - 1, demo_trials, demo_trials));
  }
  if (teacher != "oracle" && teacher != "tui" && teacher != "external" &&
      teacher != "approve-all") {
    throw std::invalid_argument("--teacher must be oracle, tui, external or approve-all, got '" +
                                teacher + "'");
  }
  if (teacher == "tui" && (isatty(STDIN_FILENO) == 0 || isatty(STDOUT_FILENO) == 0)) {
    throw std::invalid_argument(
        "--teacher tui opens the station in this terminal, but stdin or stdout is not a "
        "terminal (piped?); run without the pipe, or use --teacher external and start the "
        "station in another terminal");
  }
  const std::string name = person_name();
  if (name.empty() || name.size() > 64 ||
      name.find_first_of(" \t\n'\"\\$`;&|<>()") != std::string::npos) {
    throw std::invalid_argument(
        "--teacher-name must be 1 to 64 characters without spaces or "
        "shell characters, got '" +
        name + "'");
  }
  if (jobs < 1 || jobs > 16) throw std::invalid_argument("--jobs must be in [1, 16]");
  if (domain_id > 232) throw std::invalid_argument("--domain must be in [0, 232]");
  if (oracle_confirm != "robot" && oracle_confirm != "truth") {
    throw std::invalid_argument("--oracle-confirm must be robot or truth, got '" + oracle_confirm +
                                "'");
  }
  if (oracle_rollouts < 1) throw std::invalid_argument("--rollouts must be positive");
  if (oracle_validation_rollouts < 2) {
    throw std::invalid_argument("--validation-rollouts must be at least 2");
  }
  if (!std::isfinite(oracle_min_gain_s) || oracle_min_gain_s < 0.0) {
    throw std::invalid_argument("--min-gain-s must be non-negative seconds");
  }
  if (demo_mode != "demo" && demo_mode != "ask" && demo_mode != "both") {
    throw std::invalid_argument("--demo-mode must be demo, ask or both, got '" + demo_mode + "'");
  }
  if (!from_session.empty() && demo_mode == "both") {
    throw std::invalid_argument(
        "--from-session evaluates the one session it reads: drop --demo-mode both");
  }
  if (store_backend != "sqlite" && store_backend != "etcd") {
    throw std::invalid_argument("--store-backend must be sqlite or etcd");
  }
  if (etcd_members < 1 || etcd_members > 7) {
    throw std::invalid_argument("--etcd-members must be in [1, 7]");
  }
  if (store_backend == "etcd" && etcd_endpoints.empty() && reuse_db) {
    throw std::invalid_argument(
        "--reuse-db with --store-backend etcd needs --etcd-endpoints (the cluster it starts is "
        "new every run)");
  }
#ifndef CDEMO_HAVE_ETCD
  if (store_backend == "etcd") {
    throw std::invalid_argument("--store-backend etcd: built without the etcd engine");
  }
#endif
}

namespace {

// Before a fresh start deletes the database: its live corrections are exported into
// the results folder, and the launcher says so. A database that cannot be exported is
// not deleted (the run stops).
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Where the store keeps its data, as corrections_store options: the file, or the etcd
// cluster and prefix.
std::vector<std::string> engine_args(const ExperimentOptions& o, const std::string& endpoints,
                                     const std::string& db, const std::string& prefix) {
  if (o.store_backend != "etcd") return {"--db", db};
  return {"--backend", "etcd", "--etcd-endpoints", endpoints, "--etcd-prefix", prefix};
}

std::vector<std::string> engine_args(const ExperimentOptions& o, const std::string& endpoints) {
  return engine_args(o, endpoints, o.data_dir + "/corrections.db", o.etcd_prefix);
}

void keep_a_copy(const ExperimentOptions& o, const std::vector<std::string>& engine,
                 const std::string& db, const std::string& results) {
  if (o.store_backend != "etcd" && !fs::exists(db)) return;
  const std::string copy = results + "/previous_corrections.json";
  std::vector<std::string> args = engine;
  args.insert(args.end(), {"--log-level", "warn", "export", copy});
  ChildProcess exporter(program(o, "corrections_store/corrections_store"), args,
                        results + "/logs/previous_export");
  const int status = exporter.wait(120s);
  if (o.store_backend == "etcd" && status == 1 &&
      read_text(results + "/logs/previous_export.err").find("no corrections store here") !=
          std::string::npos) {
    return;  // nothing under the prefix yet
  }
  if (status != 0 || !fs::exists(copy)) {
    if (status < 0) (void)exporter.terminate(2s);
    throw std::runtime_error("cannot export " + db + " before starting fresh (status " +
                             std::to_string(status) + ", see " + results +
                             "/logs/previous_export.err); it is left as it is: use --reuse-db "
                             "to continue with it, or move it away");
  }
  std::size_t count = 0;
  try {
    std::ifstream in(copy);
    count = nlohmann::json::parse(in).at("corrections").size();
  } catch (const std::exception& error) {
    throw std::runtime_error(copy + ": the export of " + db + " does not read back (" +
                             error.what() + "); the database is left as it is");
  }
  spdlog::warn(
      "{} held {} live corrections: exported to {} before starting fresh (--reuse-db "
      "keeps the database)",
      db, count, copy);
}

// A fresh start on a named cluster: the store's keys under the prefix go (after
// keep_a_copy exported them).
void clear_etcd_prefix(const std::string& prefix, const std::string& endpoints) {
#ifdef CDEMO_HAVE_ETCD
  store::etcd::ClientOptions client_options;
  client_options.endpoints.clear();
  std::stringstream in(endpoints);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) client_options.endpoints.push_back(item);
  }
  auto client = store::etcd::Client::connect(client_options);
  if (!client) throw std::runtime_error("etcd " + endpoints + ": " + client.error().message);
  const auto r = client.value()->txn(
      {}, {store::etcd::Op{
              store::etcd::Op::Kind::kDeleteRange, prefix, {}, store::etcd::prefix_end(prefix)}});
  if (r.status != store::etcd::CallStatus::kOk) {
    throw std::runtime_error("etcd " + endpoints + ": cannot clear " + prefix + ": " + r.message);
  }
#else
  (void)prefix;
  (void)endpoints;
#endif
}

std::string prepare_folders(const ExperimentOptions& o, const std::string& endpoints) {
  const std::string results =
      o.results_dir.empty()
          ? fmt::format("results/{:%Y%m%d-%H%M%S}", fmt::localtime(std::time(nullptr)))
          : o.results_dir;
  fs::create_directories(results + "/logs");
  fs::create_directories(o.data_dir);
  if (!o.reuse_db) {
    const std::string db = o.data_dir + "/corrections.db";
    keep_a_copy(o, engine_args(o, endpoints), db, results);
    // Each teaching's store (ask beside demo has its own) starts fresh.
    for (const auto& teaching : teachings(o, results)) {
      if (o.store_backend == "etcd") {
        clear_etcd_prefix(teaching.etcd_prefix, endpoints);
      } else {
        for (const char* suffix : {"", "-wal", "-shm", ".lock"}) fs::remove(teaching.db + suffix);
      }
    }
    for (const auto& entry : fs::directory_iterator(o.data_dir)) {
      // Robot caches and outboxes belong to the database they came from.
      const auto extension = entry.path().extension();
      if (extension == ".json" || extension == ".jsonl") fs::remove(entry.path());
    }
  }
  return results;
}

// Two runs on one machine may draw the same domain (100 + pid % 100): a partition of
// their own keeps one run's robots from submitting to the other's store (seen: five
// corrections of a concurrent run's demonstration landed in this one's database).
ExperimentOptions with_partition(ExperimentOptions o) {
  if (o.partition.empty()) {
    std::random_device entropy;
    o.partition = fmt::format("experiment-{}-{:08x}", getpid(), entropy());
  }
  return o;
}

}  // namespace

namespace {

// What one teaching's session left: its summary, its store's counts and its cells.
struct Taught {
  DemoSummary demo;
  Collected collected;
  TeachingSummary summary;
};

// One teaching: its store, its demonstration (none with --from-session: the session
// had it), then every configuration on every case from its store. The cells are
// appended to `cells`. Returns 0, or the exit status.
int teach_and_evaluate(const ExperimentOptions& o, const Teaching& teaching,
                       const std::vector<Configuration>& configs, const std::string& endpoints,
                       const std::string& results, dds::Participant& participant,
                       const TrialCounter& counter, std::vector<Cell>& cells, Taught& taught) {
  const std::string logs = results + "/logs";
  const std::string dom = std::to_string(participant.domain_id());
  std::vector<std::string> store_args =
      engine_args(o, endpoints, teaching.db, teaching.etcd_prefix);
  store_args.insert(store_args.end(),
                    {"--domain", dom, "--partition", o.partition, "--log-level", "info"});
  ChildProcess store(program(o, "corrections_store/corrections_store"), store_args,
                     logs + "/store" + teaching.tag);
  store_client::StoreStatusMonitor store_status(participant);
  if (!store_status.wait_reachable(20s)) {
    spdlog::error("the corrections store did not come up; see {}/store{}.err", logs, teaching.tag);
    return 1;
  }
  spdlog::info("{} store up at revision {}", teaching.mode, store_status.revision());
  if (o.from_session.empty() && o.demo_trials > 0 &&
      !run_demonstration(o, dom, results, counter, teaching, taught.demo, taught.summary)) {
    spdlog::error("the {} session did not finish", teaching.mode);
    return util::StopSignal::requested() ? 130 : 1;
  }
  if (taught.demo.deadline_fallbacks > 0) {
    spdlog::warn(
        "{} demonstration decisions fell back at their deadline: the clock, not the teacher, "
        "decided them, so a rerun may differ (experiment.json: reproducible_by_construction)",
        taught.demo.deadline_fallbacks);
  }
  // What was collected.
  const core::DecisionConfig decision;
  store_client::LiveCorrectionSet collected(participant, 0x30000000U + teaching.demo_robot,
                                            decision, "");
  if (!store_status.wait_reachable(10s) ||
      !collected.wait_for_revision(store_status.revision(), 20s)) {
    spdlog::error("cannot read the collected corrections from the store");
    return 1;
  }
  taught.collected =
      Collected{collected.size(core::DecisionPoint::kAction),
                collected.size(core::DecisionPoint::kDribbleDirection), collected.revision()};
  taught.summary.action_corrections = taught.collected.action;
  taught.summary.direction_corrections = taught.collected.direction;
  // Evaluation: every configuration on every case from this store.
  auto eval = evaluation_jobs(o, dom, results, configs, teaching.eval_robot);
  if (!run_jobs(eval, o.jobs, logs, "evaluation" + teaching.tag, eval.size() * o.eval_trials,
                counter, o.progress)) {
    spdlog::error("the evaluation did not finish");
    return util::StopSignal::requested() ? 130 : 1;
  }
  store.terminate(5s);
  for (std::size_t i = 0; i < eval.size(); ++i) {
    cells.push_back(read_cell(eval[i].results, configs[i % configs.size()].label));
  }
  return 0;
}

// The configurations a teaching is evaluated in: all for the first; ask beside demo
// adds only its HA+CD (the HA cells are the same).
std::vector<Configuration> configurations_of(const ExperimentOptions& o, const Teaching& teaching,
                                             bool first, const std::string& results) {
  if (first) {
    auto configs = configurations(o, results);
    if (teaching.label != "HA+CD") {
      for (auto& c : configs) {
        if (c.label == "HA+CD") c.label = teaching.label;
      }
    }
    return configs;
  }
  return {{teaching.label, "ha_cd" + teaching.tag, "ha+cd", o.decision_config, {}}};
}

}  // namespace

int run_experiment(const ExperimentOptions& given) {
  const auto wall_start = std::chrono::steady_clock::now();
  const ExperimentOptions o = with_partition(given);
  const int domain = o.domain_id >= 0 ? o.domain_id : 100 + static_cast<int>(getpid() % 100);
  std::string endpoints = o.etcd_endpoints;
#ifdef CDEMO_HAVE_ETCD
  // The etcd cluster it starts (--store-backend etcd without --etcd-endpoints): new
  // every run, stopped when the run ends.
  std::unique_ptr<store::etcd::LocalCluster> cluster;
  if (o.store_backend == "etcd" && endpoints.empty()) {
    const std::string folder = o.data_dir + "/etcd";
    fs::remove_all(folder);
    fs::create_directories(folder);
    cluster = std::make_unique<store::etcd::LocalCluster>(
        folder, store::etcd::LocalCluster::Options{o.etcd_members, 0, "etcd"});
    if (!cluster->wait_ready()) {
      spdlog::error("the etcd cluster did not come up; see {}/etcd-m*.err", folder);
      return 1;
    }
    endpoints = cluster->endpoints_text();
    spdlog::info("started an etcd cluster of {} members at {}", o.etcd_members, endpoints);
  }
#endif
  const std::string results = prepare_folders(o, endpoints);
  const std::string db = o.data_dir + "/corrections.db";
  const auto plan = teachings(o, results);
  std::vector<Taught> taught(plan.size());
  if (!o.from_session.empty()) {
    const auto from = load_session_corrections(o, engine_args(o, endpoints), db, results);
    taught.front().demo.trials = from.trials;
    taught.front().demo.simulated_s = from.simulated_s;
  }
  spdlog::info("results in {}; DDS domain {}, partition {}; store {}{}", results, domain,
               o.partition,
               o.store_backend == "etcd" ? "etcd " + endpoints + " " + o.etcd_prefix : db,
               o.reuse_db ? " (reused)" : " (fresh)");

  dds::DdsOptions dds_options;
  dds_options.domain_id = domain;
  dds_options.partition = o.partition;
  dds::Participant participant(dds_options, "experiment");
  TrialCounter counter(participant);
  std::vector<Cell> cells;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const auto configs = configurations_of(o, plan[i], i == 0, results);
    taught[i].summary.mode = plan[i].mode;
    taught[i].summary.label = plan[i].label;
    if (const int status = teach_and_evaluate(o, plan[i], configs, endpoints, results, participant,
                                              counter, cells, taught[i]);
        status != 0) {
      return status;
    }
  }
  // format_intervals and Table I group the cells by case, ask's beside demo's.
  std::vector<TeachingSummary> summaries;
  if (o.from_session.empty()) {
    for (const auto& t : taught) summaries.push_back(t.summary);
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  report(o, results, cells, taught.front().demo, taught.front().collected, summaries, wall_s,
         domain);
  return 0;
}

}  // namespace cdemo::experiment
