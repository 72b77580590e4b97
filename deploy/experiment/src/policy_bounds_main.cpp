// cdemo_policy_bounds: what teaching could achieve on a layout at best (fixed policies
// in the simulator, and how often a stored correction would match later), so that a
// result that does not improve can be told apart from a teacher that does not teach.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <stdexcept>

#include "cdemo/experiment/policy_bounds.hpp"
#include "cdemo/formats/config_files.hpp"
#include "cdemo/util/cli_checks.hpp"
#include "cdemo/util/logging.hpp"
#include "cdemo/util/program.hpp"
#include "cdemo/util/signals.hpp"

namespace {

struct Options {
  std::vector<std::string> scenarios;
  std::string config_path;
  int trials = 400;
  std::uint32_t first_trial = 20000;
  std::string log_level = "info";
};

int run(const Options& o) {
  cdemo::experiment::PolicyBoundsConfig config;
  config.trials = o.trials;
  config.first_trial = o.first_trial;
  if (!o.config_path.empty()) {
    auto loaded = cdemo::formats::load_decision_config(o.config_path);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    config.decision = loaded.value();
  }
  for (const auto& path : o.scenarios) {
    auto scenario = cdemo::sim::load_scenario(path);
    if (!scenario) throw std::runtime_error(scenario.error().message);
    const auto bounds = cdemo::experiment::compute_policy_bounds(
        scenario.value(), config, [] { return cdemo::util::StopSignal::requested(); },
        [&](int done, int total) {
          spdlog::debug("{}: {} of {} policies played", path, done, total);
          if (done % 8 == 0 || done == total) {
            spdlog::info("{}: {}/{} policies", scenario.value().name, done, total);
          }
        });
    if (cdemo::util::StopSignal::requested()) {
      spdlog::warn("stopped by signal {}", cdemo::util::StopSignal::signal_number());
      return 1;
    }
    std::cout << cdemo::experiment::format_policy_bounds(scenario.value().name, bounds,
                                                         config.decision.tau)
              << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Plays fixed policies on each layout in the simulator's truth-based skills (the oracle "
      "teacher's rollouts) and prints their time to goal with failures counted at the limit, "
      "success and fouls; then, after the best first dribble, how often a later state would "
      "find one of k stored corrections above tau. It bounds what teaching can achieve "
      "(docs/results.md)."};
  app.set_config("--settings", "", "read these options from a TOML/INI file");
  Options o;
  app.add_option("scenarios", o.scenarios, "scenario files (scenarios/*.yaml)")->required();
  app.add_option("--config", o.config_path, "decision config (YAML); default: the paper's");
  app.add_option("--trials", o.trials, "trials per policy")
      ->capture_default_str()
      ->check(CLI::Range(2, 1'000'000));
  app.add_option("--first-trial", o.first_trial, "index of the first trial (seeds follow it)")
      ->capture_default_str();
  app.add_option("--log-level", o.log_level, cdemo::util::kLogLevelHelp)->capture_default_str();
  if (const int bad = cdemo::util::refuse_bad_settings(app, argc, argv); bad != 0) return bad;
  CLI11_PARSE(app, argc, argv);
  if (auto logging = cdemo::util::init_logging("policy_bounds", o.log_level); !logging) {
    std::cerr << logging.error().message << "\n";
    return 2;
  }
  return cdemo::util::run_program([] {}, [&] { return run(o); });
}
