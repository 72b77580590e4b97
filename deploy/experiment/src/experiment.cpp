#include "cdemo/experiment/experiment.hpp"

#include <cdemo/msg/cdemoPubSubTypes.h>
#include <fmt/chrono.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/experiment/tables.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/util/child_process.hpp"
#include "cdemo/util/progress.hpp"
#include "cdemo/util/signals.hpp"

namespace cdemo::experiment {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using util::ChildProcess;

std::string scenario_name(const std::string& path) { return fs::path(path).stem().string(); }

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

// Runs jobs, at most `parallel` at once, showing progress by trials counted over DDS.
// Returns false if stopped by a signal or a job failed.
bool run_jobs(std::vector<Job>& jobs, int parallel, const std::string& logs,
              const std::string& stage, std::size_t total_trials, const TrialCounter& counter,
              bool progress_on) {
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
    std::this_thread::sleep_for(20ms);
  }
  progress.finish();
  if (util::StopSignal::requested()) {
    for (auto& j : jobs) {
      if (j.process) j.process->terminate(3s);
    }
    return false;
  }
  return ok;
}

Cell read_cell(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": missing (did the robot fail?)");
  return cell_from_results(nlohmann::json::parse(in));
}

}  // namespace

void ExperimentOptions::validate() const {
  if (cases.empty()) throw std::invalid_argument("--cases: at least one scenario");
  for (const auto& c : cases) {
    if (!fs::exists(c)) throw std::invalid_argument("--cases: no such file " + c);
  }
  if (eval_trials == 0) throw std::invalid_argument("--eval-trials must be at least 1");
  if (teacher != "oracle" && teacher != "tui" && teacher != "external" &&
      teacher != "approve-all") {
    throw std::invalid_argument("--teacher must be oracle, tui, external or approve-all, got '" +
                                teacher + "'");
  }
  if (jobs < 1 || jobs > 16) throw std::invalid_argument("--jobs must be in [1, 16]");
  if (domain_id > 232) throw std::invalid_argument("--domain must be in [0, 232]");
  if (oracle_rollouts < 1) throw std::invalid_argument("--rollouts must be positive");
}

int run_experiment(const ExperimentOptions& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  const int domain = o.domain_id >= 0 ? o.domain_id : 100 + static_cast<int>(getpid() % 100);
  const std::string results =
      o.results_dir.empty()
          ? fmt::format("results/{:%Y%m%d-%H%M%S}", fmt::localtime(std::time(nullptr)))
          : o.results_dir;
  const std::string logs = results + "/logs";
  fs::create_directories(logs);
  fs::create_directories(o.data_dir);
  const std::string db = o.data_dir + "/corrections.db";
  if (!o.reuse_db) {
    for (const char* suffix : {"", "-wal", "-shm", ".lock"}) fs::remove(db + suffix);
    for (const auto& entry : fs::directory_iterator(o.data_dir)) {
      if (entry.path().extension() == ".json") fs::remove(entry.path());  // robot caches
    }
  }
  const bool person = o.teacher == "tui" || o.teacher == "external";
  const int deadline = o.deadline_ms > 0 ? o.deadline_ms : (person ? 120000 : 5000);
  const std::string dom = std::to_string(domain);
  spdlog::info("results in {}; DDS domain {}; database {}{}", results, dom, db,
               o.reuse_db ? " (reused)" : " (fresh)");

  // 1. The store, and our own view of it.
  ChildProcess store(program(o, "corrections_store/corrections_store"),
                     {"--db", db, "--domain", dom, "--log-level", "info"}, logs + "/store");
  dds::DdsOptions dds_options;
  dds_options.domain_id = domain;
  dds::Participant participant(dds_options, "experiment");
  store_client::StoreStatusMonitor store_status(participant);
  TrialCounter counter(participant);
  if (!store_status.wait_reachable(20s)) {
    spdlog::error("the corrections store did not come up; see {}/store.err", logs);
    return 1;
  }
  const auto start_revision = store_status.revision();
  spdlog::info("store up at revision {}", start_revision);

  // 2. The demonstration session: one robot per case in demo mode, one teacher.
  std::vector<Job> demo;
  std::unique_ptr<ChildProcess> teacher;
  if (o.demo_trials > 0) {
    std::vector<std::string> teacher_args{"--domain", dom, "--teacher-id", o.teacher};
    if (o.teacher == "external") {
      std::cout << "Waiting for a teacher station. In another terminal (or over SSH) run:\n  "
                << program(o, "teacher_station/teacher_station") << " --domain " << dom
                << " --teacher-id <your name>\n";
      std::cout.flush();
    } else if (o.teacher == "tui") {
      teacher_args.push_back("--log-file");
      teacher_args.push_back(logs + "/teacher_station.log");
      std::cout << "The teacher station opens now: answer the robots' requests "
                   "(h shows the keys). The evaluation starts when the robots are done.\n";
      std::cout.flush();
      ChildProcess::Options terminal;
      terminal.inherit_terminal = true;
      teacher = std::make_unique<ChildProcess>(program(o, "teacher_station/teacher_station"),
                                               teacher_args, logs + "/teacher", terminal);
    } else {
      teacher_args.insert(teacher_args.end(),
                          {"--auto", o.teacher, "--rollouts", std::to_string(o.oracle_rollouts),
                           "--log-level", "info"});
      teacher = std::make_unique<ChildProcess>(program(o, "teacher_station/teacher_station"),
                                               teacher_args, logs + "/teacher");
    }
    std::uint32_t robot = 11;
    for (const auto& c : o.cases) {
      const auto name = scenario_name(c);
      Job j;
      j.label = "demo_" + name;
      j.program = program(o, "robot_agent/app/robot_agent");
      j.results = results + "/" + j.label + ".json";
      j.args = {"--scenario",
                c,
                "--trials",
                std::to_string(o.demo_trials),
                "--mode",
                "demo",
                "--robot-id",
                std::to_string(robot++),
                "--domain",
                dom,
                "--deadline-ms",
                std::to_string(deadline),
                "--wait-teacher-ms",
                "20000",
                "--results",
                j.results,
                "--plot",
                results + "/" + j.label + ".png",
                "--publish-results",
                "--no-progress",
                "--log-level",
                o.log_level};
      demo.push_back(std::move(j));
    }
    // Demonstrations run side by side, as robots on one field would.
    const bool ok =
        run_jobs(demo, static_cast<int>(demo.size()), logs, "demonstration",
                 o.demo_trials * o.cases.size(), counter, o.progress && o.teacher != "tui");
    if (teacher) {
      teacher->terminate(5s);
      teacher.reset();
    }
    if (!ok) {
      spdlog::error("the demonstration session did not finish");
      return util::StopSignal::requested() ? 130 : 1;
    }
  }

  // 3. What was collected.
  const core::DecisionConfig decision;
  store_client::LiveCorrectionSet collected(participant, 0x30000000U, decision, "");
  if (!store_status.wait_reachable(10s) ||
      !collected.wait_for_revision(store_status.revision(), 20s)) {
    spdlog::error("cannot read the collected corrections from the store");
    return 1;
  }
  const auto action_corrections = collected.size(core::DecisionPoint::kAction);
  const auto direction_corrections = collected.size(core::DecisionPoint::kDribbleDirection);

  // 4. Evaluation: HA and HA+CD on every case from the common database.
  std::vector<Job> eval;
  std::uint32_t robot = 21;
  for (const auto& c : o.cases) {
    for (const std::string mode : {"ha", "ha+cd"}) {
      const auto name = scenario_name(c);
      Job j;
      const std::string tag = mode == "ha" ? "ha" : "ha_cd";
      j.label = "eval_" + name + "_" + tag;
      j.program = program(o, "robot_agent/app/robot_agent");
      j.results = results + "/" + j.label + ".json";
      j.args = {"--scenario",
                c,
                "--trials",
                std::to_string(o.eval_trials),
                "--first-trial",
                std::to_string(o.first_eval_trial),
                "--mode",
                mode,
                "--robot-id",
                std::to_string(robot),
                "--domain",
                dom,
                "--results",
                j.results,
                "--plot",
                results + "/" + name + "_" + tag + ".png",
                "--plot-trials",
                "5",
                "--publish-results",
                "--no-progress",
                "--log-level",
                o.log_level};
      if (mode == "ha+cd") {
        j.args.insert(j.args.end(),
                      {"--cache", o.data_dir + "/robot" + std::to_string(robot) + "_cache.json"});
      }
      ++robot;
      eval.push_back(std::move(j));
    }
  }
  if (!run_jobs(eval, o.jobs, logs, "evaluation", eval.size() * o.eval_trials, counter,
                o.progress)) {
    spdlog::error("the evaluation did not finish");
    return util::StopSignal::requested() ? 130 : 1;
  }
  store.terminate(5s);

  // 5. Tables, files.
  std::vector<Cell> cells;
  for (const auto& j : eval) cells.push_back(read_cell(j.results));
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::cout << "\n" << format_table_one(cells, o.table_rows) << "\n";
  std::cout << "Over " << o.eval_trials << " trials per cell (mean over goals; 95% intervals):\n"
            << format_intervals(cells) << "\n";
  std::cout << fmt::format(
      "Corrections collected in {} demonstration trials per case: {} action, {} dribble "
      "direction (the paper: 42 and 21 in a 30-minute session).\n",
      o.demo_trials, action_corrections, direction_corrections);
  std::cout << fmt::format("Wall time {}. Results, pictures and logs: {}\n",
                           util::format_minutes(wall_s), results);

  {
    std::ofstream csv(results + "/trials.csv");
    csv << trials_csv(cells);
  }
  nlohmann::json summary{{"results_dir", results},
                         {"domain", domain},
                         {"database", db},
                         {"demo_trials_per_case", o.demo_trials},
                         {"eval_trials_per_cell", o.eval_trials},
                         {"teacher", o.teacher},
                         {"corrections",
                          {{"action", action_corrections},
                           {"dribble_direction", direction_corrections},
                           {"store_revision", collected.revision()}}},
                         {"wall_s", wall_s},
                         {"cells", nlohmann::json::array()}};
  for (const auto& c : cells) {
    const auto s = cell_stats(c);
    summary["cells"].push_back({{"case", c.scenario},
                                {"mode", c.mode},
                                {"n", s.n},
                                {"goals", s.goals},
                                {"success_rate", s.success_rate},
                                {"mean_s", s.mean_s},
                                {"std_s", s.std_s},
                                {"ci95_s", {s.ci_low_s, s.ci_high_s}}});
  }
  std::ofstream(results + "/experiment.json") << summary.dump(2) << "\n";
  return 0;
}

}  // namespace cdemo::experiment
