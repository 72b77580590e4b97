#pragma once

namespace cdemo::sim {

// Figures of the simulated 2010 Nao and its skills. docs/simulation.md gives the
// source or the reasoning for each default. validate() throws core::ConfigError
// naming the key, e.g. "walk.forward_speed".

struct WalkConfig {
  double forward_speed = 0.08;   // m/s: 2 steps/s of the 0.04 m default StepX
  double sideways_speed = 0.04;  // m/s
  double turn_rate = 0.35;       // rad/s, about 20 deg/s
  double omni_range = 0.4;       // m: shorter walks step sideways instead of turning first
  double start_stop_s = 1.0;     // s: starting and stopping the walk engine
  double time_noise = 0.10;      // relative standard deviation of a walk's duration
  double position_noise = 0.02;  // m, standard deviation of the final position per axis
  double heading_noise = 0.05;   // rad, standard deviation of the final heading
  double avoid_margin = 0.05;    // m kept between robot footprints when detouring
};

struct ApproachConfig {
  double behind_distance = 0.20;  // m from the robot's centre to the ball's when ready to kick
};

struct LineUpConfig {
  double mean_s = 6.0;  // s of fine stepping in front of the ball
  double sd_s = 2.0;
  double min_s = 2.0;
};

struct HeadConfig {
  double pan_speed = 1.5;           // rad/s
  double pan_limit = 1.15;          // rad: +-66 deg with the 47.8 deg camera covers the 180 deg fan
  int scan_steps = 7;               // images taken per free-space scan, evenly over +-pan_limit
  double dwell_s = 0.3;             // s per image: settle and grab
  double scan_tilt = 0.35;          // rad down while scanning for free space
  double ball_visible_range = 5.0;  // m: farther balls are not found by the scan
  double camera_half_fov = 0.417;   // rad, half of the 47.8 deg horizontal field of view
};

struct KickVariantConfig {
  double distance_mean = 1.0;  // m the ball rolls on a clean carpet
  double distance_sd = 0.3;
  double direction_sd = 0.14;  // rad around the aimed bearing
  double motion_s = 2.0;       // s the kick motion lasts
};

struct KickConfig {
  KickVariantConfig strong{4.0, 0.8, 0.10, 3.0};
  KickVariantConfig weak{1.0, 0.3, 0.14, 2.0};
  double forward_max_bearing = 0.61;   // rad (35 deg): forward kick up to here
  double side_max_bearing = 1.92;      // rad (110 deg): side kick up to here, else turn first
  double side_distance_factor = 0.7;   // side kicks roll shorter ...
  double side_direction_factor = 1.6;  // ... and scatter more
  double side_motion_extra_s = 0.5;
  double orbit_rate = 0.3;             // rad/s turning around the ball to aim
  double misalign_probability = 0.08;  // a poor line-up: the kick scatters much more
  double misalign_direction_factor = 3.0;
};

struct BallConfig {
  double rolling_deceleration = 0.35;  // m/s^2 on the carpet
  double post_restitution = 0.5;
  double time_step = 0.01;          // s of simulated time per integration step
  double stop_speed = 0.02;         // m/s: the ball is at rest below this
  double record_interval_s = 0.05;  // path points for trajectory pictures
};

struct SimConfig {
  WalkConfig walk;
  ApproachConfig approach;
  LineUpConfig line_up;
  HeadConfig head;
  KickConfig kick;
  BallConfig ball;
  // Sets every noise figure to zero: nominal outcomes, for tests and for reading
  // placements.
  bool noiseless = false;
  bool record_trajectory = true;  // off in rollouts

  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

}  // namespace cdemo::sim
