#pragma once

#include <string>

#include "cdemo/behavior/step_trace.hpp"

// Watches a trial's steps for the loops that keep a robot from ever finishing: no ball
// seen for a long time, a line-up that keeps sending the robot back to approaching, a
// ball lost again and again before the kick. It names the cause of a timeout, and the
// FSM asks it when to stop repeating a skill. Robot-side: it sees only the StepTrace.
namespace cdemo::behavior {

struct StuckMonitorConfig {
  // A timeout with no ball percept for this long is "stuck: no ball seen".
  double no_ball_s = 30.0;
  // This many line-ups since the last kick that ended with the ball too far from the
  // line-up spot (or lost) make a timeout "stuck: line-up repeated".
  int line_up_repeats = 6;

  void validate() const;  // throws std::invalid_argument naming the field
};

class StuckMonitor {
 public:
  explicit StuckMonitor(StuckMonitorConfig config = {});

  void reset();
  void observe(const StepTrace& step);

  // Seconds since a camera last saw the ball (since the trial began when it never did).
  [[nodiscard]] double unseen_s(double now_s) const { return now_s - last_seen_s_; }
  // Line-ups since the last kick that did not lead to a kick.
  [[nodiscard]] int failed_line_ups() const { return failed_line_ups_; }
  [[nodiscard]] int kicks() const { return kicks_; }
  [[nodiscard]] int decisions() const { return decisions_; }

  // Why a trial that ran out of time at `now_s` did: "stuck: no ball seen for 212 s",
  // "stuck: 9 fouls since the last clean kick, the ball put back each time",
  // "stuck: line-up repeated 14 times", "stuck: ball lost before the kick 9 times", or,
  // when nothing repeated, "slow: 5 kicks, the last at 540 s" or "slow: no kick".
  [[nodiscard]] std::string timeout_cause(double now_s) const;

 private:
  StuckMonitorConfig config_;
  double last_seen_s_ = 0.0;
  double last_kick_s_ = -1.0;
  int failed_line_ups_ = 0;
  int lost_before_kick_ = 0;
  int fouls_since_clean_kick_ = 0;
  int kicks_ = 0;
  int decisions_ = 0;
};

}  // namespace cdemo::behavior
