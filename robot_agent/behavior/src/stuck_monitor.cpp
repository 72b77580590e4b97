#include "cdemo/behavior/stuck_monitor.hpp"

#include <cmath>
#include <stdexcept>

namespace cdemo::behavior {

void StuckMonitorConfig::validate() const {
  if (!std::isfinite(no_ball_s) || no_ball_s <= 0.0 || no_ball_s > 3600.0) {
    throw std::invalid_argument("StuckMonitorConfig.no_ball_s must be in (0, 3600] seconds");
  }
  if (line_up_repeats < 1 || line_up_repeats > 1000) {
    throw std::invalid_argument("StuckMonitorConfig.line_up_repeats must be in [1, 1000]");
  }
}

StuckMonitor::StuckMonitor(StuckMonitorConfig config) : config_(config) { config_.validate(); }

void StuckMonitor::reset() {
  last_seen_s_ = 0.0;
  last_kick_s_ = -1.0;
  fouls_since_clean_kick_ = 0;
  failed_line_ups_ = 0;
  lost_before_kick_ = 0;
  kicks_ = 0;
  decisions_ = 0;
}

void StuckMonitor::observe(const StepTrace& step) {
  for (const auto& sighting : step.sightings) {
    if (sighting.seen) last_seen_s_ = step.end_s;
  }
  if (step.decided) ++decisions_;
  if (step.foul) ++fouls_since_clean_kick_;
  if (step.kicked && !step.foul) fouls_since_clean_kick_ = 0;
  if (step.kicked) {
    ++kicks_;
    last_kick_s_ = step.end_s;
    failed_line_ups_ = 0;
    lost_before_kick_ = 0;
    return;
  }
  // A line-up that did not go on to the free-space scan, and a ball lost on the way from
  // the search to the kick, are the repeats that can loop.
  if (step.state == "line_up" && step.next_state != "scan_free_space" &&
      step.next_state != "finished") {
    ++failed_line_ups_;
  }
  if ((step.state == "approach_ball" || step.state == "line_up" ||
       step.state == "scan_free_space") &&
      step.next_state == "search_ball") {
    ++lost_before_kick_;
  }
}

std::string StuckMonitor::timeout_cause(double now_s) const {
  const double unseen = unseen_s(now_s);
  if (unseen >= config_.no_ball_s) {
    return "stuck: no ball seen for " + std::to_string(std::lround(unseen)) + " s";
  }
  // Fouls first: a ball the robot cannot reach without touching a defender sends it back
  // (the referee puts the ball back) whichever skill touched.
  if (fouls_since_clean_kick_ >= config_.line_up_repeats) {
    return "stuck: " + std::to_string(fouls_since_clean_kick_) +
           " fouls since the last clean kick, the ball put back each time";
  }
  if (failed_line_ups_ >= config_.line_up_repeats) {
    return "stuck: line-up repeated " + std::to_string(failed_line_ups_) + " times";
  }
  if (lost_before_kick_ >= config_.line_up_repeats) {
    return "stuck: ball lost before the kick " + std::to_string(lost_before_kick_) + " times";
  }
  if (kicks_ == 0) return "slow: no kick";
  return "slow: " + std::to_string(kicks_) + " kick" + (kicks_ == 1 ? "" : "s") + ", the last at " +
         std::to_string(std::lround(last_kick_s_)) + " s";
}

}  // namespace cdemo::behavior
