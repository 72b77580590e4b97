// cdemo_sweep: plays the hand-coded robot over many start positions and layouts and says
// where it does not get going, times out or gets stuck, with the cause of each timeout.
// Parses options, builds the layouts, plays them, reports.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "cdemo/sweep/layouts.hpp"
#include "cdemo/sweep/sweep.hpp"
#include "cdemo/util/cli_checks.hpp"
#include "cdemo/util/logging.hpp"
#include "cdemo/util/program.hpp"
#include "cdemo/util/progress.hpp"
#include "cdemo/util/signals.hpp"

namespace {

using cdemo::util::in_range;

struct Options {
  std::vector<std::string> kinds = {"start", "near", "random"};
  std::string scenario_path = "scenarios/case1.yaml";
  cdemo::sweep::StartSweep start;
  double bearing_step_deg = 0.0;
  cdemo::sweep::RandomLayouts random;
  cdemo::sweep::SweepConfig sweep;
  std::size_t worst = 10;
  std::string worst_dir;
  std::string layouts_dir;
  bool fail_on_no_decision = false;
  bool progress = true;
  std::string log_level = "info";
};

std::vector<cdemo::sim::Scenario> build_layouts(const Options& o) {
  // The base layout is read only when a sweep of it is asked for.
  std::optional<cdemo::sim::Scenario> base;
  for (const auto& kind : o.kinds) {
    if (kind == "random" || base) continue;
    auto loaded = cdemo::sim::load_scenario(o.scenario_path);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    base = std::move(loaded).value();
  }
  std::vector<cdemo::sim::Scenario> layouts;
  for (const auto& kind : o.kinds) {
    std::vector<cdemo::sim::Scenario> more;
    if (kind == "start") {
      auto start = o.start;
      if (o.bearing_step_deg > 0.0) {
        start.bearings.clear();
        for (double deg = -180.0; deg < 180.0 - 1e-9; deg += o.bearing_step_deg) {
          start.bearings.push_back(deg * std::numbers::pi / 180.0);
        }
      }
      more = cdemo::sweep::start_sweep(*base, start);
    } else if (kind == "near") {
      more = cdemo::sweep::near_features(*base);
    } else {
      more = cdemo::sweep::random_layouts(o.random);
    }
    spdlog::info("{}: {} layouts", kind, more.size());
    layouts.insert(layouts.end(), more.begin(), more.end());
  }
  return layouts;
}

void write_worst(const Options& o, const std::vector<cdemo::sweep::LayoutResult>& results) {
  if (o.worst_dir.empty()) return;
  std::filesystem::create_directories(o.worst_dir);
  const double within = o.sweep.first_decision_s;
  const auto order = cdemo::sweep::worst_first(results, within);
  std::size_t written = 0;
  for (std::size_t i = 0; i < std::min(o.worst, order.size()); ++i) {
    const auto& r = *order[i];
    // Only layouts that went wrong somehow are worth replaying.
    if (r.without_first_decision(within) == 0 && r.timeouts() == 0 &&
        r.goals() == static_cast<int>(r.trials.size())) {
      continue;
    }
    const auto path = std::filesystem::path(o.worst_dir) / (r.scenario.name + ".yaml");
    std::ofstream out(path, std::ios::trunc);
    out << cdemo::sweep::scenario_to_yaml(r.scenario);
    if (!out.flush()) throw std::runtime_error(path.string() + ": cannot write");
    ++written;
  }
  spdlog::info("{} worst layouts written to {} (robot_agent --scenario FILE replays one)", written,
               o.worst_dir);
}

void write_layouts(const std::string& dir, const std::vector<cdemo::sim::Scenario>& layouts) {
  std::filesystem::create_directories(dir);
  for (const auto& layout : layouts) {
    const auto path = std::filesystem::path(dir) / (layout.name + ".yaml");
    std::ofstream out(path, std::ios::trunc);
    out << cdemo::sweep::scenario_to_yaml(layout);
    if (!out.flush()) throw std::runtime_error(path.string() + ": cannot write");
  }
  spdlog::info("{} layouts written to {}", layouts.size(), dir);
}

int run(const Options& o) {
  const auto layouts = build_layouts(o);
  if (!o.layouts_dir.empty()) write_layouts(o.layouts_dir, layouts);
  cdemo::util::Progress progress("sweep", layouts.size(), o.progress);
  const auto results = cdemo::sweep::play_layouts(
      layouts, o.sweep, [&progress](std::size_t, std::size_t) { progress.advance(); },
      [] { return cdemo::util::StopSignal::requested(); });
  progress.finish();
  std::cout << cdemo::sweep::format_report(results, o.sweep, o.worst);
  write_worst(o, results);
  if (cdemo::util::StopSignal::requested()) {
    spdlog::warn("stopped by signal {} after {} of {} layouts",
                 cdemo::util::StopSignal::signal_number(), results.size(), layouts.size());
    return 130;
  }
  const auto summary = cdemo::sweep::summarize(results, o.sweep.first_decision_s);
  if (o.fail_on_no_decision && summary.without_first_decision > 0) {
    spdlog::error("{} trials reached no decision within {} s", summary.without_first_decision,
                  o.sweep.first_decision_s);
    return 1;
  }
  return 0;
}

void add_options(CLI::App& app, Options& o) {
  app.set_config("--settings", "", "read these options from a TOML/INI file");
  app.allow_config_extras(false);
  app.add_option("--kind", o.kinds, "layouts to play: start, near, random (several allowed)")
      ->capture_default_str()
      ->check(CLI::IsMember({"start", "near", "random"}));
  app.add_option("--scenario", o.scenario_path, "base layout of the start and near sweeps")
      ->capture_default_str();
  app.add_option("--from", o.start.from_m, "start sweep: nearest start to the ball (m)")
      ->capture_default_str()
      ->check(in_range(0.1, 8.0));
  app.add_option("--to", o.start.to_m, "start sweep: farthest start (m)")
      ->capture_default_str()
      ->check(in_range(0.1, 8.0));
  app.add_option("--step", o.start.step_m, "start sweep: step (m)")
      ->capture_default_str()
      ->check(in_range(0.001, 8.0));
  app.add_option("--bearing-step-deg", o.bearing_step_deg,
                 "start sweep: also turn the robot so that the ball is at -180..180 deg in "
                 "these steps (0: ball straight ahead only)")
      ->capture_default_str()
      ->check(in_range(0.0, 360.0));
  app.add_option("--layouts", o.random.count, "random layouts to play")
      ->capture_default_str()
      ->check(in_range(0, 1000000));
  app.add_option("--layout-seed", o.random.seed, "seed of the random layouts")
      ->capture_default_str();
  app.add_option("--min-spacing", o.random.min_spacing_m, "random layouts: defender spacing (m)")
      ->capture_default_str()
      ->check(in_range(0.3, 3.0));
  app.add_option("--trials", o.sweep.trials, "trials per layout")
      ->capture_default_str()
      ->check(in_range(1, 100000));
  app.add_option("--first-trial", o.sweep.first_trial, "trial index (and seed) of the first trial")
      ->capture_default_str();
  app.add_option("--first-decision-s", o.sweep.first_decision_s,
                 "a trial must reach its first decision within this (simulated s)")
      ->capture_default_str()
      ->check(in_range(1.0, 3600.0));
  app.add_flag("--quick", o.sweep.stop_at_first_decision,
               "stop each trial at its first decision (or at --first-decision-s)");
  app.add_option("--jobs", o.sweep.jobs, "layouts played in parallel (results do not change)")
      ->capture_default_str()
      ->check(in_range(1, 64));
  app.add_option("--worst", o.worst, "worst layouts listed (and written)")->capture_default_str();
  app.add_option("--worst-dir", o.worst_dir, "write the worst layouts as scenario files here");
  app.add_option("--layouts-dir", o.layouts_dir,
                 "also write every layout as a scenario file here (to play them elsewhere)");
  app.add_flag("--fail-on-no-decision", o.fail_on_no_decision,
               "exit 1 when any trial reached no decision within --first-decision-s");
  app.add_flag("!--no-progress", o.progress, "no progress display on stderr");
  app.add_option("--log-level", o.log_level, cdemo::util::kLogLevelHelp)->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "cdemo_sweep: plays the hand-coded robot (vision, FSM, selectors) over start positions, "
      "balls next to lines, defenders and posts, and random layouts; reports the trials that "
      "reach no decision, time out or get stuck, with each timeout's cause."};
  add_options(app, o);
  CLI11_PARSE(app, argc, argv);
  if (auto logging = cdemo::util::init_logging("cdemo_sweep", o.log_level, ""); !logging) {
    std::cerr << logging.error().message << "\n";
    return 2;
  }
  return cdemo::util::run_program(
      [&] {
        o.sweep.validate();
        if (o.start.to_m < o.start.from_m)
          throw std::invalid_argument("--to must not be below --from");
        // The folder is made when missing; its parent must then be writable.
        if (!o.worst_dir.empty() && !std::filesystem::is_directory(o.worst_dir)) {
          cdemo::util::check_writable("--worst-dir", o.worst_dir);
        }
      },
      [&] { return run(o); });
}
