// robot_agent: the dribbling robot. Parses options, builds, runs, stops.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "cdemo/agent/agent_app.hpp"
#include "cdemo/agent/status_command.hpp"
#include "cdemo/dds/cli_options.hpp"
#include "cdemo/util/cli_checks.hpp"
#include "cdemo/util/logging.hpp"
#include "cdemo/util/program.hpp"

namespace {

using cdemo::util::in_range;
using cdemo::util::kMaxDomainId;

// The options of a run: scenario, trials, mode, teacher, store, outputs.
void add_run_options(CLI::App& app, cdemo::agent::AgentOptions& o, std::string& mode_text) {
  app.set_config("--settings", "", "read these options from a TOML/INI file");
  // Required for a run (AgentOptions::validate), not for `status`.
  app.add_option("--scenario", o.scenario_path, "scenario file (scenarios/*.yaml), required");
  app.add_option("--trials", o.trials, "number of trials")
      ->capture_default_str()
      ->check(in_range<std::uint32_t>(1, 1000000));
  app.add_option("--first-trial", o.first_trial, "index of the first trial (seeds follow it)")
      ->capture_default_str()
      ->check(in_range<std::uint32_t>(0, 1000000000));
  app.add_option("--time-budget-s", o.time_budget_s,
                 "bound the session in simulated seconds: trials run until their times add up "
                 "to this, the last cut short (0: run --trials trials)")
      ->capture_default_str()
      ->check(in_range(0.0, 1e7));
  app.add_option("--min-trial-s", o.min_trial_s,
                 "with --time-budget-s: start no trial with less than this left")
      ->capture_default_str()
      ->check(in_range(0.001, 86400.0));
  app.add_option("--mode", mode_text, "ha | ha+cd | demo | ask")->capture_default_str();
  app.add_option("--robot-id", o.robot_id, "this robot's id")
      ->capture_default_str()
      ->check(in_range<std::uint32_t>(1, UINT32_MAX));
  app.add_option("--config", o.decision_config_path, "decision parameters (YAML)");
  app.add_option("--corrections", o.corrections_path,
                 "ha+cd without a store: a corrections file (JSON)");
  app.add_option("--approvals", o.approvals_path,
                 "ha+cd, beyond the paper: the teacher's approvals (corrections file); a "
                 "correction fires only where it is closer than every approval of another "
                 "choice (approval veto)")
      ->check(CLI::ExistingFile);
  app.add_flag("--approval-veto", o.approval_veto,
               "ha+cd, beyond the paper: the approval veto with the store's approvals (or, with "
               "--corrections, that file's); the paper's rule is the default");
  app.add_option("--cache", o.cache_path, "local cache of the live correction set (JSON)");
  app.add_option("--outbox", o.outbox_path,
                 "journal of corrections not yet acknowledged by the store (JSON lines, "
                 "fsync'd), resubmitted at the next start in any mode (default: "
                 "robot<id>_outbox.jsonl beside --cache, else in $STATE_DIRECTORY, "
                 "$XDG_STATE_HOME/cdemo or ~/.local/state/cdemo)");
  app.add_flag("--no-outbox", o.no_outbox,
               "keep unacknowledged corrections in memory only (lost at exit)");
  app.add_flag("--await-store", o.await_store,
               "demo/ask: after each revision wait until the store has committed it (the "
               "reproducible demonstration: the store numbers corrections in answer order); ask: "
               "also, after each answer, wait until the correction set holds all the store "
               "has committed");
  app.add_option("--deadline-ms", o.deadline_ms, "demo/ask: time the teacher has to answer")
      ->capture_default_str()
      ->check(in_range(1, 3600000));
  app.add_option("--demo-fallback", o.demo_fallback,
                 "demo: on a missed deadline use hand-coded | corrected")
      ->capture_default_str();
  app.add_option("--ask-fallback", o.ask_fallback,
                 "ask: on a missed deadline use hand-coded | corrected")
      ->capture_default_str();
  app.add_option("--ask-band", o.ask_band, "ask: also ask when |similarity - tau| < band")
      ->capture_default_str()
      ->check(in_range(0.0, 1.0));
  app.add_option("--wait-store-ms", o.wait_store_ms,
                 "wait this long at start for the correction set to catch up with the store")
      ->capture_default_str()
      ->check(in_range(0, 3600000));
  app.add_option("--wait-teacher-ms", o.wait_teacher_ms,
                 "demo/ask: wait this long at start for a teacher station")
      ->capture_default_str()
      ->check(in_range(0, 3600000));
  app.add_flag("--json", o.json, "print the results as JSON");
  app.add_option("--plot", o.plot_path,
                 "trajectory PNG (default results/<scenario>_<mode>_robot<id>.png)");
  app.add_flag("--no-plot", o.no_plot, "do not write the trajectory PNG");
  app.add_option("--plot-trials", o.plot_trials, "how many trials the picture draws")
      ->capture_default_str()
      ->check(in_range<std::size_t>(0, 1000000));
  app.add_flag("--publish-results", o.publish_results,
               "publish each trial on the DDS topic cdemo/trial_result");
  app.add_option("--results", o.results_path, "also write the JSON results to this file");
  app.add_option("--decisions", o.decisions_path,
                 "write every decision's state as JSON Lines (input of cdemo_replay)");
  app.add_option("--trace", o.trace_path,
                 "write one JSON line per FSM step (belief and truth) and one per trial, with a "
                 "timeout's cause (docs/formats.md, Trace)");
  app.add_option("--trace-keep", o.trace_keep, "which trials --trace keeps: all | failed")
      ->capture_default_str()
      ->check(CLI::IsMember({"all", "failed"}));
  app.add_flag("!--no-progress", o.progress, "no progress display on stderr");
}

struct StatusOptions {
  std::uint32_t robot_id = 0;  // 0: every robot on the domain
  double timeout_s = 5.0;
};

CLI::App* add_status_command(CLI::App& app, StatusOptions& status) {
  auto* cmd = app.add_subcommand(
      "status",
      "the robots alive on the domain, over DDS (exit 0 fine, 1 revisions at risk, 2 none)");
  cmd->add_option("--robot-id", status.robot_id, "only this robot (default: every robot)")
      ->check(in_range<std::uint32_t>(1, UINT32_MAX));
  cmd->add_option("--timeout", status.timeout_s, "seconds to wait for the robots' status")
      ->capture_default_str()
      ->check(in_range(0.1, 3600.0));
  return cmd;
}

}  // namespace

int main(int argc, char** argv) {
  cdemo::agent::AgentOptions o;
  CLI::App app{
      "robot_agent: runs the dribbling behaviour (vision, FSM, selectors) against the simulated "
      "field, camera and motion, and prints Table I style results."};
  app.require_subcommand(0, 1);
  app.fallthrough();
  std::string mode_text(cdemo::agent::to_string(o.mode));
  add_run_options(app, o, mode_text);
  cdemo::dds::add_dds_options(app, o.dds);
  StatusOptions status;
  auto* status_cmd = add_status_command(app, status);
  app.add_option("--log-level", o.log_level, cdemo::util::kLogLevelHelp)->capture_default_str();
  std::string log_file;
  app.add_option("--log-file", log_file, "append the log to this file instead of stderr");
  if (const int bad = cdemo::util::refuse_bad_settings(app, argc, argv); bad != 0) return bad;
  CLI11_PARSE(app, argc, argv);

  if (auto logging = cdemo::util::init_logging("robot_agent", o.log_level, log_file); !logging) {
    std::cerr << logging.error().message << "\n";
    return 2;
  }
  if (status_cmd->parsed()) {
    const auto timeout = std::chrono::milliseconds(static_cast<long>(status.timeout_s * 1000));
    const auto robot = status.robot_id == 0 ? std::nullopt : std::optional(status.robot_id);
    return cdemo::util::run_program(
        [] {}, [&] { return cdemo::agent::print_robot_status(o.dds, robot, timeout); });
  }
  return cdemo::util::run_program(
      [&] {
        const auto mode = cdemo::agent::parse_agent_mode(mode_text);
        if (!mode) {
          throw std::invalid_argument("--mode must be ha, ha+cd, demo or ask, got '" + mode_text +
                                      "'");
        }
        o.mode = *mode;
        o.validate();
      },
      [&] { return cdemo::agent::run_agent(o); });
}
