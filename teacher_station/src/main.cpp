// teacher_station: the teacher in the loop. Interactive (ncurses) by default;
// `--auto POLICY` answers headless with a scripted teacher.
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "cdemo/dds/cli_options.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/formats/config_files.hpp"
#include "cdemo/station/policy.hpp"
#include "cdemo/station/station_model.hpp"
#include "cdemo/station_link/ping_echo.hpp"
#include "cdemo/station_link/station_link.hpp"
#include "cdemo/util/cli_checks.hpp"
#include "cdemo/util/logging.hpp"
#include "cdemo/util/signals.hpp"
#include "curses_ui.hpp"
#include "headless.hpp"
#include "oracle_factory.hpp"

namespace {

namespace dds = cdemo::dds;
namespace util = cdemo::util;
namespace core = cdemo::core;
namespace station = cdemo::station;
namespace station_app = cdemo::station_app;
namespace station_link = cdemo::station_link;
namespace formats = cdemo::formats;

// Everything the station can be told.
struct StationOptions {
  dds::DdsOptions dds;
  std::string teacher_id = "teacher";
  std::uint32_t client_id = 0;
  std::string auto_policy;
  std::string config_path;
  std::string log_level = "info";
  std::string log_file;
  station_app::HeadlessOptions headless;
  long truth_wait_ms = station_app::HeadlessOptions{}.truth_wait.count();
  station_app::OracleOptions oracle;
  long idle_redraw_ms = 1000;
  bool answer_pings = false;
  std::string session_path;  // "" = no session file
};

void add_options(CLI::App& app, StationOptions& o) {
  app.set_config("--settings", "", "read these options from a TOML/INI file");
  dds::add_dds_options(app, o.dds);
  app.add_option("--teacher-id", o.teacher_id, "who the answers and corrections come from")
      ->capture_default_str();
  app.add_option("--client-id", o.client_id,
                 "store client id for undo (default: 100000 + process id)")
      ->check(util::in_range<std::uint32_t>(1, UINT32_MAX));
  app.add_option("--auto", o.auto_policy,
                 "answer headless with a scripted teacher: approve-all, approve-after-truth, "
                 "revise-all, alternate, silent or oracle");
  app.add_option("--idle-redraw-ms", o.idle_redraw_ms,
                 "interactive: redraw this often while no request is pending (keys and "
                 "samples redraw at once)")
      ->check(util::in_range(10L, 3600000L))
      ->capture_default_str();
  app.add_flag("--answer-pings", o.answer_pings,
               "echo raw DDS pings (cdemo/ping -> cdemo/pong), the floor the round-trip bench "
               "measures against");
  app.add_option("--config", o.config_path, "decision configuration (YAML)");
  app.add_option("--max-answers", o.headless.max_answers,
                 "headless: stop after N answers (0: never)")
      ->check(util::in_range<std::uint64_t>(0, 1000000000));
  app.add_option("--silent-after", o.headless.silent_after,
                 "headless: stop answering after N answers, keep running (0: never)")
      ->check(util::in_range<std::uint64_t>(0, 1000000000));
  app.add_option("--truth-wait-ms", o.truth_wait_ms,
                 "headless: how long the oracle waits for the world truth")
      ->check(util::in_range(0L, 60000L))
      ->capture_default_str();
  app.add_option("--session", o.session_path,
                 "record the session here (JSON Lines, docs/formats.md \"Session file\"): "
                 "every request, answer, trial outcome and world truth");
  app.add_option("--canonical-robots", o.headless.canonical_robots,
                 "headless: answer these robots one at a time in (session time, robot) order, "
                 "once each of them waits or is done (the reproducible demonstration)")
      ->check(util::in_range<std::uint32_t>(1, UINT32_MAX));
  app.add_option("--rollouts", o.oracle.rollouts,
                 "oracle: screening simulations per candidate choice")
      ->check(util::in_range(1, 10000))
      ->capture_default_str();
  app.add_option("--validation-rollouts", o.oracle.validation_rollouts,
                 "oracle: fresh simulations that confirm a revision against the robot's choice")
      ->check(util::in_range(2, 10000))
      ->capture_default_str();
  app.add_option("--min-gain-s", o.oracle.min_gain_s,
                 "oracle: revise only for a confirmed expected gain of this many seconds")
      ->check(util::in_range(0.0, 600.0))
      ->capture_default_str();
  app.add_option("--max-revisions", o.oracle.max_revisions,
                 "oracle: the session's budget of revisions, then approve (0: no limit)")
      ->check(util::in_range(0, 1000000))
      ->capture_default_str();
  app.add_option("--oracle-confirm", o.oracle.confirm_skills,
                 "oracle: confirm corrections in the robot's own skills on the perception error "
                 "model (robot) or in the simulator's truth-based skills (truth)")
      ->capture_default_str()
      ->check(CLI::IsMember({"robot", "truth"}));
  app.add_option("--seed", o.oracle.seed, "oracle: seed of its simulations")
      ->check(util::in_range<std::uint64_t>(0, UINT64_MAX))
      ->capture_default_str();
  app.add_option("--log-level", o.log_level, util::kLogLevelHelp)->capture_default_str();
  app.add_option("--log-file", o.log_file,
                 "interactive mode: write logs here (the screen has its own log pane)");
}

// The scripted teacher of --auto, null for the interactive station; false (logged)
// when it cannot be made.
bool make_policy(const StationOptions& o, const core::DecisionConfig& decision_config,
                 std::unique_ptr<station::Policy>& policy) {
  if (o.auto_policy.empty()) return true;
  if (o.auto_policy == "oracle") {
    // In the canonical order the oracle must not depend on how far each robot's copy
    // of the store has caught up: it keeps its own (docs/algorithms.md).
    station_app::OracleOptions oracle = o.oracle;
    oracle.own_match_model = !o.headless.canonical_robots.empty();
    auto made = station_app::make_oracle(decision_config, oracle);
    if (!made) {
      spdlog::error("--auto oracle: {}", made.error().message);
      return false;
    }
    policy = std::move(made).value();
  } else {
    policy = station::make_simple_policy(o.auto_policy);
  }
  if (!policy) {
    spdlog::error(
        "--auto: unknown policy '{}' (approve-all, approve-after-truth, revise-all, alternate, "
        "silent, oracle)",
        o.auto_policy);
    return false;
  }
  return true;
}

int run_interactive(const StationOptions& o, station_link::StationLink& link,
                    const core::DecisionConfig& decision_config) {
  if (isatty(STDIN_FILENO) == 0 || isatty(STDOUT_FILENO) == 0) {
    spdlog::error("the interactive station needs a terminal; use --auto POLICY without one");
    return 2;
  }
  if (o.log_file.empty()) {
    spdlog::set_level(spdlog::level::off);  // stderr would scribble over the screen
  } else {
    auto logger = spdlog::basic_logger_mt("teacher_station_file", o.log_file);
    logger->set_level(spdlog::get_level());
    logger->flush_on(spdlog::level::info);  // a decision is on disk when it is made
    spdlog::set_default_logger(logger);
  }
  station::StationModel model(o.teacher_id, decision_config.slot_count);
  model.set_decision_config(decision_config);
  // Every line of the log pane (each decision, expiry, undo, redo, outcome) goes to
  // the log file too.
  model.set_log_sink([](const station::LogLine& line) {
    if (line.warning) {
      spdlog::warn("{}", line.text);
    } else {
      spdlog::info("{}", line.text);
    }
  });
  model.log("teacher " + o.teacher_id + " on domain " + std::to_string(o.dds.domain_id) +
                "; waiting for robots",
            0);
  return station_app::run_curses(link, model, decision_config.max_range_m,
                                 std::chrono::milliseconds(o.idle_redraw_ms));
}

int run_station(StationOptions& o) {
  o.headless.truth_wait = std::chrono::milliseconds(o.truth_wait_ms);
  if (o.client_id == 0) o.client_id = 100000U + static_cast<std::uint32_t>(getpid());
  dds::validate(o.dds);
  auto loaded = formats::decision_config_or_default(o.config_path);
  if (!loaded) {
    spdlog::error("{}", loaded.error().message);
    return 2;
  }
  const core::DecisionConfig decision_config = loaded.value();
  std::unique_ptr<station::Policy> policy;
  if (!make_policy(o, decision_config, policy)) return 2;
  util::StopSignal stop;  // before ncurses, so that SIGINT/SIGTERM stay ours
  dds::Participant participant(o.dds, "teacher_station/" + o.teacher_id);
  station_link::StationLink link(participant, decision_config, o.teacher_id, o.client_id);
  std::shared_ptr<cdemo::session::Writer> session;
  if (!o.session_path.empty()) {
    auto opened = cdemo::session::Writer::open(o.session_path, o.teacher_id,
                                               o.auto_policy.empty() ? "person" : o.auto_policy,
                                               decision_config);
    if (!opened) {
      spdlog::error("--session: {}", opened.error().message);
      return 2;
    }
    session = std::move(opened).value();
    link.record_session(session);
  }
  struct CloseSession {
    std::shared_ptr<cdemo::session::Writer>& session;
    ~CloseSession() {
      if (session) session->close();
    }
  } close_session{session};
  std::unique_ptr<station_link::PingEcho> pings;
  if (o.answer_pings) pings = std::make_unique<station_link::PingEcho>(participant);
  if (!policy) return run_interactive(o, link, decision_config);
  spdlog::info("teacher {} answering headless with {} on domain {}", o.teacher_id, policy->name(),
               o.dds.domain_id);
  return station_app::run_headless(link, *policy, o.headless);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Teacher station: approve or revise the robots' decisions over DDS."};
  StationOptions o;
  add_options(app, o);
  if (const int bad = cdemo::util::refuse_bad_settings(app, argc, argv); bad != 0) return bad;
  CLI11_PARSE(app, argc, argv);
  if (auto logging = util::init_logging("teacher_station", o.log_level); !logging) {
    std::cerr << "teacher_station: " << logging.error().message << "\n";
    return 2;
  }
  try {
    return run_station(o);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    std::cerr << "teacher_station: " << error.what() << "\n";
    return 1;
  }
}
