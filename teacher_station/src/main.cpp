// teacher_station: the teacher in the loop. Interactive (ncurses) by default;
// `--auto POLICY` answers headless with a scripted teacher.
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "cdemo/dds/participant.hpp"
#include "cdemo/formats/config_files.hpp"
#include "cdemo/station/policy.hpp"
#include "cdemo/station/station_model.hpp"
#include "cdemo/station_link/station_link.hpp"
#include "cdemo/util/logging.hpp"
#include "cdemo/util/signals.hpp"
#include "curses_ui.hpp"
#include "headless.hpp"
#include "oracle_factory.hpp"

int main(int argc, char** argv) {
  namespace dds = cdemo::dds;
  namespace util = cdemo::util;
  namespace core = cdemo::core;
  namespace station = cdemo::station;
  namespace station_app = cdemo::station_app;
  namespace station_link = cdemo::station_link;
  namespace formats = cdemo::formats;
  CLI::App app{"Teacher station: approve or revise the robots' decisions over DDS."};
  dds::DdsOptions dds_options;
  std::string teacher_id = "teacher";
  std::uint32_t client_id = 0;
  std::string auto_policy;
  std::string config_path;
  std::string log_level = "info";
  std::string log_file;
  station_app::HeadlessOptions headless;
  long truth_wait_ms = headless.truth_wait.count();
  station_app::OracleOptions oracle;
  app.add_option("--domain", dds_options.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--qos-file", dds_options.qos_file, "Fast DDS XML profiles file");
  app.add_option("--participant-profile", dds_options.participant_profile,
                 "participant profile in the QoS file")
      ->capture_default_str();
  app.add_option("--partition", dds_options.partition, "DDS partition");
  app.add_option("--teacher-id", teacher_id, "who the answers and corrections come from")
      ->capture_default_str();
  app.add_option("--client-id", client_id,
                 "store client id for undo (default: 100000 + process id)");
  app.add_option("--auto", auto_policy,
                 "answer headless with a scripted teacher: approve-all, revise-all, alternate, "
                 "silent or oracle");
  app.add_option("--config", config_path, "decision configuration (YAML)");
  app.add_option("--max-answers", headless.max_answers,
                 "headless: stop after N answers (0: never)");
  app.add_option("--silent-after", headless.silent_after,
                 "headless: stop answering after N answers, keep running (0: never)");
  app.add_option("--truth-wait-ms", truth_wait_ms,
                 "headless: how long the oracle waits for the world truth")
      ->check(CLI::Range(0L, 60000L))
      ->capture_default_str();
  app.add_option("--rollouts", oracle.rollouts,
                 "oracle: screening simulations per candidate choice")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_option("--validation-rollouts", oracle.validation_rollouts,
                 "oracle: fresh simulations that confirm a revision against the robot's choice")
      ->check(CLI::Range(2, 10000))
      ->capture_default_str();
  app.add_option("--min-gain-s", oracle.min_gain_s,
                 "oracle: revise only for a confirmed expected gain of this many seconds")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  app.add_option("--max-revisions", oracle.max_revisions,
                 "oracle: the session's budget of revisions, then approve (0: no limit)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  app.add_option("--seed", oracle.seed, "oracle: seed of its simulations")->capture_default_str();
  app.add_option("--log-level", log_level, util::kLogLevelHelp)->capture_default_str();
  app.add_option("--log-file", log_file,
                 "interactive mode: write logs here (the screen has its own log pane)");
  CLI11_PARSE(app, argc, argv);

  if (auto logging = util::init_logging("teacher_station", log_level); !logging) {
    std::cerr << "teacher_station: " << logging.error().message << "\n";
    return 2;
  }
  headless.truth_wait = std::chrono::milliseconds(truth_wait_ms);
  if (client_id == 0) client_id = 100000U + static_cast<std::uint32_t>(getpid());
  try {
    dds::validate(dds_options);
    core::DecisionConfig decision_config;
    if (!config_path.empty()) {
      auto loaded = formats::load_decision_config(config_path);
      if (!loaded) {
        spdlog::error("{}", loaded.error().message);
        return 2;
      }
      decision_config = loaded.value();
    }
    std::unique_ptr<station::Policy> policy;
    if (!auto_policy.empty()) {
      if (auto_policy == "oracle") {
        auto made = station_app::make_oracle(decision_config, oracle);
        if (!made) {
          spdlog::error("--auto oracle: {}", made.error().message);
          return 2;
        }
        policy = std::move(made).value();
      } else {
        policy = station::make_simple_policy(auto_policy);
      }
      if (!policy) {
        spdlog::error(
            "--auto: unknown policy '{}' (approve-all, revise-all, alternate, silent, "
            "oracle)",
            auto_policy);
        return 2;
      }
    }
    util::StopSignal stop;  // before ncurses, so that SIGINT/SIGTERM stay ours
    dds::Participant participant(dds_options, "teacher_station/" + teacher_id);
    station_link::StationLink link(participant, decision_config, teacher_id, client_id);
    if (policy) {
      spdlog::info("teacher {} answering headless with {} on domain {}", teacher_id, policy->name(),
                   dds_options.domain_id);
      return station_app::run_headless(link, *policy, headless);
    }
    if (isatty(STDIN_FILENO) == 0 || isatty(STDOUT_FILENO) == 0) {
      spdlog::error("the interactive station needs a terminal; use --auto POLICY without one");
      return 2;
    }
    if (log_file.empty()) {
      spdlog::set_level(spdlog::level::off);  // stderr would scribble over the screen
    } else {
      auto logger = spdlog::basic_logger_mt("teacher_station_file", log_file);
      logger->set_level(spdlog::get_level());
      spdlog::set_default_logger(logger);
    }
    station::StationModel model(teacher_id, decision_config.slot_count);
    model.log("teacher " + teacher_id + " on domain " + std::to_string(dds_options.domain_id) +
                  "; waiting for robots",
              0);
    return station_app::run_curses(link, model, decision_config.max_range_m);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    std::cerr << "teacher_station: " << error.what() << "\n";
    return 1;
  }
}
