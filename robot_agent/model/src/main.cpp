// cdemo_perception_model: measures the robot's perception errors (rendered images
// through the ball detector and the visual sonar, against the simulator's truth) and
// prints the error model that the oracle teacher's rollouts play (docs/simulation.md).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <stdexcept>

#include "cdemo/formats/config_files.hpp"
#include "cdemo/robot_model/measure.hpp"
#include "cdemo/robot_model/validate.hpp"
#include "cdemo/util/cli_checks.hpp"
#include "cdemo/util/logging.hpp"
#include "cdemo/util/program.hpp"

namespace {

struct Options {
  std::vector<std::string> scenarios = {"scenarios/case1.yaml", "scenarios/case2.yaml",
                                        "scenarios/case3.yaml"};
  std::string config_path;
  int ball_samples = 3000;
  int scans = 400;
  std::uint64_t seed = 1;
  bool cpp = false;
  int validate_trials = 0;
  std::uint32_t first_trial = 1000;
  std::string log_level = "info";
};

int run(const Options& o) {
  cdemo::robot_model::MeasureConfig config;
  config.ball_samples = o.ball_samples;
  config.scans = o.scans;
  config.seed = o.seed;
  if (!o.config_path.empty()) {
    auto loaded = cdemo::formats::load_decision_config(o.config_path);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    config.decision = loaded.value();
  }
  for (const auto& path : o.scenarios) {
    auto scenario = cdemo::sim::load_scenario(path);
    if (!scenario) throw std::runtime_error(scenario.error().message);
    config.scenarios.push_back(scenario.value());
  }
  if (o.validate_trials > 0) {
    cdemo::robot_model::ValidationConfig validation;
    validation.trials = o.validate_trials;
    validation.first_trial = o.first_trial;
    validation.decision = config.decision;
    const auto rows = cdemo::robot_model::validate_model(
        config.scenarios, validation,
        [](int done, int total) { spdlog::info("played {} of {} trials", done, total); });
    std::cout << cdemo::robot_model::format_validation(rows);
    return 0;
  }
  const auto measurement = cdemo::robot_model::measure_perception(config, [](int done, int total) {
    spdlog::info("measured {} of {} placements", done, total);
  });
  std::cout << (o.cpp ? cdemo::robot_model::model_to_cpp(measurement.model)
                      : cdemo::robot_model::format_measurement(measurement));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Measures the robot's perception errors: places the robot and the ball at random on the "
      "given layouts, renders both cameras, runs the ball detector and the visual sonar, and "
      "compares them with the simulator's truth. Prints the error model (Markdown tables, or "
      "the C++ of PerceptionErrorModel::measured_defaults with --cpp) and how the model's "
      "states spread against the camera's (docs/simulation.md)."};
  app.set_config("--settings", "", "read these options from a TOML/INI file");
  Options o;
  app.add_option("scenarios", o.scenarios, "layouts whose defenders are used (scenarios/*.yaml)")
      ->capture_default_str();
  app.add_option("--config", o.config_path, "decision config (YAML); default: the paper's");
  app.add_option("--ball-samples", o.ball_samples, "robot and ball placements (two images each)")
      ->capture_default_str()
      ->check(CLI::Range(100, 10'000'000));
  app.add_option("--scans", o.scans, "free-space pans (five images each)")
      ->capture_default_str()
      ->check(CLI::Range(20, 1'000'000));
  app.add_option("--seed", o.seed, "seed of the placements")->capture_default_str();
  app.add_flag("--cpp", o.cpp, "print the model as the body of measured_defaults()");
  app.add_option("--validate", o.validate_trials,
                 "instead of measuring: play this many trials per layout and policy (HA, slot 2 "
                 "first, slot 10 first) through the cameras and on the model, and compare")
      ->check(CLI::Range(2, 100000));
  app.add_option("--first-trial", o.first_trial, "--validate: the first trial's index (seed)")
      ->capture_default_str();
  app.add_option("--log-level", o.log_level, cdemo::util::kLogLevelHelp)->capture_default_str();
  if (const int bad = cdemo::util::refuse_bad_settings(app, argc, argv); bad != 0) return bad;
  CLI11_PARSE(app, argc, argv);
  if (auto logging = cdemo::util::init_logging("perception_model", o.log_level); !logging) {
    std::cerr << logging.error().message << "\n";
    return 2;
  }
  return cdemo::util::run_program([] {}, [&] { return run(o); });
}
