#include "cdemo/sim/sim_config.hpp"

#include <cmath>
#include <string>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/geometry/nao.hpp"

namespace cdemo::sim {
namespace {

void positive(double value, const std::string& key) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw core::ConfigError(key, "must be a positive number, got " + std::to_string(value));
  }
}

void non_negative(double value, const std::string& key) {
  if (!std::isfinite(value) || value < 0.0) {
    throw core::ConfigError(key, "must be a non-negative number, got " + std::to_string(value));
  }
}

void fraction(double value, const std::string& key) {
  if (!std::isfinite(value) || value < 0.0 || value > 1.0) {
    throw core::ConfigError(key, "must be in [0, 1], got " + std::to_string(value));
  }
}

void validate_variant(const KickVariantConfig& v, const std::string& prefix) {
  positive(v.distance_mean, prefix + ".distance_mean");
  non_negative(v.distance_sd, prefix + ".distance_sd");
  non_negative(v.direction_sd, prefix + ".direction_sd");
  non_negative(v.motion_s, prefix + ".motion_s");
}

}  // namespace

void SimConfig::validate() const {
  positive(walk.forward_speed, "walk.forward_speed");
  positive(walk.sideways_speed, "walk.sideways_speed");
  positive(walk.turn_rate, "walk.turn_rate");
  non_negative(walk.omni_range, "walk.omni_range");
  non_negative(walk.start_stop_s, "walk.start_stop_s");
  if (!std::isfinite(walk.time_noise) || walk.time_noise < 0.0 || walk.time_noise > 0.5) {
    throw core::ConfigError("walk.time_noise",
                            "must be in [0, 0.5], got " + std::to_string(walk.time_noise));
  }
  non_negative(walk.position_noise, "walk.position_noise");
  non_negative(walk.heading_noise, "walk.heading_noise");
  non_negative(walk.avoid_margin, "walk.avoid_margin");
  positive(approach.behind_distance, "approach.behind_distance");
  non_negative(line_up.mean_s, "line_up.mean_s");
  non_negative(line_up.sd_s, "line_up.sd_s");
  non_negative(line_up.min_s, "line_up.min_s");
  positive(head.pan_speed, "head.pan_speed");
  if (!std::isfinite(head.pan_limit) || head.pan_limit <= 0.0 ||
      head.pan_limit > geometry::kNaoHeadYawLimit) {
    throw core::ConfigError("head.pan_limit", "must be in (0, " +
                                                  std::to_string(geometry::kNaoHeadYawLimit) +
                                                  "] rad (the Nao's head yaw range), got " +
                                                  std::to_string(head.pan_limit));
  }
  if (head.scan_steps < 1 || head.scan_steps > 64) {
    throw core::ConfigError("head.scan_steps",
                            "must be between 1 and 64, got " + std::to_string(head.scan_steps));
  }
  non_negative(head.dwell_s, "head.dwell_s");
  if (!std::isfinite(head.scan_tilt)) throw core::ConfigError("head.scan_tilt", "must be finite");
  positive(head.ball_visible_range, "head.ball_visible_range");
  positive(head.camera_half_fov, "head.camera_half_fov");
  validate_variant(kick.strong, "kick.strong");
  validate_variant(kick.weak, "kick.weak");
  positive(kick.forward_max_bearing, "kick.forward_max_bearing");
  if (!std::isfinite(kick.side_max_bearing) || kick.side_max_bearing < kick.forward_max_bearing ||
      kick.side_max_bearing > 3.1416) {
    throw core::ConfigError(
        "kick.side_max_bearing",
        "must be in [kick.forward_max_bearing, pi], got " + std::to_string(kick.side_max_bearing));
  }
  positive(kick.side_distance_factor, "kick.side_distance_factor");
  positive(kick.side_direction_factor, "kick.side_direction_factor");
  non_negative(kick.side_motion_extra_s, "kick.side_motion_extra_s");
  positive(kick.orbit_rate, "kick.orbit_rate");
  fraction(kick.misalign_probability, "kick.misalign_probability");
  positive(kick.misalign_direction_factor, "kick.misalign_direction_factor");
  positive(ball.rolling_deceleration, "ball.rolling_deceleration");
  fraction(ball.post_restitution, "ball.post_restitution");
  if (!std::isfinite(ball.time_step) || ball.time_step <= 0.0 || ball.time_step > 0.05) {
    throw core::ConfigError("ball.time_step",
                            "must be in (0, 0.05] s, got " + std::to_string(ball.time_step));
  }
  positive(ball.stop_speed, "ball.stop_speed");
  positive(ball.record_interval_s, "ball.record_interval_s");
}

}  // namespace cdemo::sim
