// cdemo_experiment: the paper's experiment end to end. Parses options, runs, stops.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "cdemo/experiment/experiment.hpp"
#include "cdemo/util/cli_checks.hpp"
#include "cdemo/util/logging.hpp"
#include "cdemo/util/program.hpp"

namespace {

// Every option of the launcher, on `o` (ExperimentOptions has the defaults and meaning).
void add_options(CLI::App& app, cdemo::experiment::ExperimentOptions& o) {
  using cdemo::util::in_range;
  using cdemo::util::kMaxDomainId;
  app.set_config("--settings", "", "read these options from a TOML/INI file");
  app.add_option("--cases", o.cases, "scenario files")->capture_default_str();
  app.add_option("--protocol", o.protocol,
                 "paper: a demonstration bounded like the paper's (--demo-budget-s of simulated "
                 "time over all cases, --max-corrections); fixed: --demo-trials per case")
      ->capture_default_str();
  app.add_option("--demo-budget-s", o.demo_budget_s,
                 "paper protocol: simulated demonstration time over all cases")
      ->capture_default_str()
      ->check(in_range(1.0, 1e6));
  app.add_option("--max-corrections", o.max_corrections,
                 "paper protocol: the oracle teacher's budget of corrections (0: none)")
      ->capture_default_str()
      ->check(in_range(0, 1000000));
  app.add_option("--demo-trials", o.demo_trials,
                 "demonstration trials per case (paper protocol: the most per case)")
      ->capture_default_str()
      ->check(in_range<std::uint32_t>(1, 1000000));
  app.add_option("--demo-mode", o.demo_mode,
                 "demo: the demo robots ask the teacher at every decision point (the paper); "
                 "ask: only where their stored corrections are not decisive (confidence-based "
                 "autonomy); both: a demo session, then an ask session with its own store, each "
                 "evaluated beside the same HA (HA+CD and HA+CD ask)")
      ->capture_default_str()
      ->check(CLI::IsMember({"demo", "ask", "both"}));
  app.add_option("--config", o.decision_config,
                 "decision config (YAML) for every robot and the teacher (default: the paper's)")
      ->check(CLI::ExistingFile);
  app.add_flag("!--no-beyond", o.beyond,
               "do not evaluate the beyond-paper configuration (HA+CD+FM)");
  app.add_flag("--approval-veto", o.approval_veto,
               "also evaluate HA+CD+AV: a correction fires only where it is closer than every "
               "approval of another choice the session's teacher gave (beyond the paper)");
  app.add_option("--eval-trials", o.eval_trials, "evaluation trials per case and mode")
      ->capture_default_str()
      ->check(in_range<std::uint32_t>(1, 1000000));
  app.add_option("--table-rows", o.table_rows, "trials per cell shown in Table I")
      ->capture_default_str()
      ->check(in_range<std::uint32_t>(0, 1000));
  app.add_option("--first-eval-trial", o.first_eval_trial,
                 "trial index (and so seed) of the first evaluation trial")
      ->capture_default_str()
      ->check(in_range<std::uint32_t>(0, 1000000000));
  app.add_option("--teacher", o.teacher,
                 "oracle (simulated expert), tui (you, the ncurses station in this terminal), "
                 "external (you, a station you start elsewhere) or approve-all")
      ->capture_default_str();
  app.add_option("--teacher-name", o.teacher_name,
                 "tui/external: your name, on your answers and corrections (default: $USER)");
  app.add_option("--rollouts", o.oracle_rollouts, "oracle: screening simulations per candidate")
      ->capture_default_str()
      ->check(in_range(1, 10000));
  app.add_option("--validation-rollouts", o.oracle_validation_rollouts,
                 "oracle: simulations confirming a revision")
      ->capture_default_str()
      ->check(in_range(2, 10000));
  app.add_option("--oracle-confirm", o.oracle_confirm,
                 "oracle: confirm corrections in the robot's own skills on the measured perception "
                 "error model (robot) or in the simulator's truth-based skills (truth)")
      ->capture_default_str()
      ->check(CLI::IsMember({"robot", "truth"}));
  app.add_option("--min-gain-s", o.oracle_min_gain_s,
                 "oracle: the least confirmed gain worth a correction")
      ->capture_default_str()
      ->check(in_range(0.0, 600.0));
  app.add_option("--data-dir", o.data_dir, "where the store's database lives")
      ->capture_default_str();
  app.add_option("--results-dir", o.results_dir, "results folder (default results/<date-time>)");
  app.add_flag("--reuse-db", o.reuse_db, "keep the existing database instead of starting fresh");
  app.add_option("--store-backend", o.store_backend,
                 "the store's engine: sqlite (in --data-dir) or etcd")
      ->capture_default_str()
      ->check(CLI::IsMember({"sqlite", "etcd"}));
  app.add_option("--etcd-endpoints", o.etcd_endpoints,
                 "etcd: a running cluster (comma-separated host:port); default: start one")
      ->capture_default_str();
  app.add_option("--etcd-members", o.etcd_members, "etcd: members of the cluster it starts")
      ->capture_default_str()
      ->check(in_range(1, 7));
  app.add_option("--etcd-prefix", o.etcd_prefix, "etcd: the store's key prefix")
      ->capture_default_str();
  app.add_option("--jobs", o.jobs, "robot processes evaluated at once")
      ->capture_default_str()
      ->check(in_range(1, 256));
  app.add_option("--partition", o.partition,
                 "DDS partition of every process of the run (default: one drawn for this run)");
  app.add_option("--domain", o.domain_id, "DDS domain id (default: from the process id)")
      ->check(in_range(0, kMaxDomainId));
  app.add_option("--deadline-ms", o.deadline_ms,
                 "demo: time the teacher has per decision (default 5000, 120000 for a person: tui, "
                 "external)")
      ->check(in_range(0, 3600000));
  app.add_option("--answer-order", o.answer_order,
                 "canonical: a scripted teacher answers the demo robots in (simulated time, "
                 "robot) order, so reruns give the same corrections whatever the load and "
                 "--jobs; arrival: as requests arrive (the first versions' behaviour)")
      ->capture_default_str();
  app.add_option("--session", o.session_path,
                 "the session file the teacher station records (default: "
                 "<results>/session.jsonl)");
  app.add_option("--from-session", o.from_session,
                 "evaluate the corrections a recorded session taught, without a teacher or "
                 "demonstration (with --config: under another decision config)")
      ->check(CLI::ExistingFile);
  app.add_option("--bin-dir", o.bin_dir, "build tree with the programs (default: this one's)");
  app.add_flag("!--no-progress", o.progress, "no progress display");
  app.add_option("--log-level", o.log_level, cdemo::util::kLogLevelHelp)->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  cdemo::experiment::ExperimentOptions o;
  CLI::App app{
      "cdemo_experiment: starts a corrections store, runs a demonstration session on the paper's "
      "cases with a teacher (the oracle, or you in the ncurses station), then evaluates HA and "
      "HA+CD from the collected corrections, each robot its own process over DDS, and prints "
      "Table I with 95% confidence intervals."};
  add_options(app, o);
  if (const int bad = cdemo::util::refuse_bad_settings(app, argc, argv); bad != 0) return bad;
  CLI11_PARSE(app, argc, argv);
  o.command_line.assign(argv, argv + argc);
  // A closed pipe on stdout (| head, a terminal gone) must not kill the launcher before
  // it stops its children: writes then fail instead.
  std::signal(SIGPIPE, SIG_IGN);

  if (auto logging = cdemo::util::init_logging("experiment", o.log_level); !logging) {
    std::cerr << logging.error().message << "\n";
    return 2;
  }
  if (o.bin_dir.empty()) {
    // This binary is <build>/deploy/experiment/cdemo_experiment.
    o.bin_dir = std::filesystem::canonical("/proc/self/exe")
                    .parent_path()
                    .parent_path()
                    .parent_path()
                    .string();
  }
  return cdemo::util::run_program([&] { o.validate(); },
                                  [&] { return cdemo::experiment::run_experiment(o); });
}
