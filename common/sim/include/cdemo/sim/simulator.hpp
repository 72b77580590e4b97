#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string_view>
#include <vector>

#include "cdemo/sim/field.hpp"
#include "cdemo/core/outcome.hpp"
#include "cdemo/sim/sim_config.hpp"
#include "cdemo/sim/world_state.hpp"

namespace cdemo::sim {

// How a trial ended: core::Outcome, shared with the robot and the station.
using Outcome = core::Outcome;
using core::is_terminal;
using core::to_string;

enum class KickStrength : std::uint8_t { kStrong, kWeak };  // shoot, dribble
enum class KickVariant : std::uint8_t { kForward, kSideLeft, kSideRight };
[[nodiscard]] std::string_view to_string(KickStrength strength);
[[nodiscard]] std::string_view to_string(KickVariant variant);

// Pieces of a trial for trajectory pictures: the paper draws dribbles dashed,
// shots solid and foul replacements thin.
enum class SegmentKind : std::uint8_t { kShot, kDribble, kReplacement, kWalk };
struct TrajectorySegment {
  SegmentKind kind = SegmentKind::kWalk;
  std::vector<Vec2> points;  // first is the start, last the end
  double start_s = 0.0;
  double end_s = 0.0;
};

enum class EventKind : std::uint8_t { kFoul, kPostHit, kGoal, kOwnGoal, kOut, kMissed, kTimeout };
struct SimEvent {
  EventKind kind = EventKind::kFoul;
  double time_s = 0.0;
  Vec2 where = Vec2::Zero();
};

// What one primitive did.
struct StepReport {
  double duration_s = 0.0;           // simulated seconds it took
  int fouls = 0;                     // defenders touched during it
  Outcome outcome = Outcome::kNone;  // the trial's outcome after it
};

// Where the foot meets the ball when the robot kicks a ball that is not exactly at the
// kicking spot (estimate-driven kicks only; docs/simulation.md gives the reasoning). The
// offset is the true ball centre minus the spot, split along the foot's swing and
// across it.
struct FootContactConfig {
  // The front of the Nao foot seen from above, as a circle: a ball hit off-centre by
  // `across` leaves along the contact normal, asin(across / (toe_radius + ball radius))
  // off the swing, and with cos^2 of that angle of the kick's distance.
  double toe_radius = 0.05;
  // Beyond this across the swing the foot misses the ball (half the foot's width).
  double max_across = 0.045;
  // Along the swing: a ball up to this much nearer still gets a full kick (the swing
  // starts early), one up to max_long farther is met late, losing up to half of the
  // distance; farther still the foot does not reach it.
  double max_short = 0.04;
  double max_long = 0.05;
  double late_distance_loss = 0.5;

  // Throws core::ConfigError naming the key, e.g. "foot_contact.max_across".
  void validate() const;
};

struct KickReport : StepReport {
  KickVariant variant = KickVariant::kForward;
  Vec2 start = Vec2::Zero();      // ball before the kick
  Vec2 end = Vec2::Zero();        // ball at rest (or where the trial ended)
  double aimed_bearing = 0.0;     // world bearing the robot aimed at
  double actual_bearing = 0.0;    // world bearing the ball left in
  double nominal_distance = 0.0;  // m it would roll on an empty carpet
  // Estimate-driven kicks: where the true ball was relative to the kicking spot, in the
  // robot frame, and whether the foot met it at all (truth-based kicks always do).
  Vec2 contact_offset = Vec2::Zero();
  bool touched = true;
};

// The simulated world of one trial: ground truth, a seeded random source and the
// robot's skills as primitives that advance simulated time. Not thread-safe; one
// simulator per thread.
class Simulator {
 public:
  // Throws core::ConfigError for an invalid config, std::invalid_argument for a
  // non-positive time limit or a world whose bodies are not finite.
  Simulator(WorldState world, const SimConfig& config, std::uint64_t seed, double time_limit_s,
            FootContactConfig foot_contact = {});

  [[nodiscard]] const WorldState& world() const { return world_; }
  [[nodiscard]] const SimConfig& config() const { return config_; }
  [[nodiscard]] double time_limit_s() const { return time_limit_s_; }
  [[nodiscard]] Outcome outcome() const { return outcome_; }
  [[nodiscard]] bool finished() const { return is_terminal(outcome_); }
  [[nodiscard]] int fouls() const { return fouls_; }
  [[nodiscard]] int kicks() const { return kicks_; }
  [[nodiscard]] const std::vector<TrajectorySegment>& trajectory() const { return trajectory_; }
  [[nodiscard]] const std::vector<SimEvent>& events() const { return events_; }
  [[nodiscard]] std::mt19937_64& rng() { return rng_; }
  [[nodiscard]] const FootContactConfig& foot_contact() const { return foot_contact_; }
  // Estimate-driven kicks whose foot did not meet the ball.
  [[nodiscard]] int missed_contacts() const { return missed_contacts_; }

  // --- Truth-based skills. The oracle's rollouts (policy.cpp) use these: they read the
  // true ball, and line_up() leaves the robot exactly behind it. ---

  // Walks to `target` with the omnidirectional walk, detouring around defenders
  // (footprints inflated by walk.avoid_margin). Touching a defender is a foul: the
  // robot stops there, steps clear, and the ball is put back.
  StepReport walk_to(const Pose2& target);
  // Walks to behind_distance behind the ball on the line from the robot to the ball,
  // ending facing the ball.
  StepReport approach_ball();
  // Fine alignment: the robot ends exactly behind the ball along its heading.
  StepReport line_up();
  // Moves the head; time is the pan travel at head.pan_speed.
  StepReport pan_head(double pan, double tilt);
  // The free-space scan before a decision: head.scan_steps images from +pan_limit
  // to -pan_limit, then back to centre. `on_image` (optional) sees the world at
  // each image, e.g. to render the camera view.
  StepReport scan_free_space(const std::function<void(const WorldState&)>& on_image = {});
  // True when the ball could be seen by panning the head from where the robot stands.
  [[nodiscard]] bool ball_findable() const;
  // "Search for the ball": a head sweep; if the ball is still out of sight, turning
  // in place towards it and looking again. Ends with the head on the ball.
  StepReport search_ball();
  // Kicks towards `target_bearing` (world frame): a forward kick within
  // kick.forward_max_bearing of the heading, a side kick up to kick.side_max_bearing,
  // otherwise the robot first turns around the ball. The ball then rolls with
  // friction, bounces off posts, and the outcome is decided on the way.
  KickReport kick(KickStrength strength, double target_bearing);

  // --- Estimate-driven skills: commands in the robot's own frame, as a robot's motion
  // engine takes them. The true ball is used only by the physics of the kick. ---

  // Walks to `target` given in the robot's frame (x forward, y left, heading relative).
  StepReport walk_relative(const Pose2& target);
  // Turns on the spot by `angle` (positive left), with the walk's heading error.
  StepReport turn_in_place(double angle);
  // Moves the head and waits head.dwell_s for a still image.
  StepReport look(double pan, double tilt);
  // Fine stepping (line_up durations), keeping the heading, until the ball believed at
  // `believed_ball` (robot frame) lies behind_distance straight ahead. The robot ends
  // where it believes it should; the true ball may be elsewhere.
  StepReport line_up_to(const Vec2& believed_ball);
  // Kicks towards `bearing` (robot frame) the ball believed at `believed_ball` (robot
  // frame): the robot orbits about the believed ball to aim, then the foot meets the
  // true ball as FootContactConfig says. A missed ball stays where it is.
  KickReport kick_believed(KickStrength strength, double bearing, const Vec2& believed_ball);

  // Advances the clock by `seconds` (e.g. a teacher's answer time); false and
  // kTimeout when the limit is reached.
  bool wait(double seconds);

 private:
  struct Circle {
    Vec2 centre;
    double radius;
  };
  bool advance(double seconds);
  void set_outcome(Outcome outcome, const Vec2& where);
  void foul(const Vec2& where);
  double gauss(double sd);
  [[nodiscard]] std::vector<Vec2> plan_path(const Vec2& from, const Vec2& to) const;
  void detour(const Vec2& from, const Vec2& to, int depth, std::vector<Vec2>& out) const;
  [[nodiscard]] double walk_duration(const std::vector<Vec2>& path, double start_heading,
                                     double end_heading) const;
  // Index of the first defender the robot's footprint touches on a -> b, and the
  // fraction along the segment; -1 if none.
  [[nodiscard]] int first_touch(const Vec2& a, const Vec2& b, double& fraction) const;
  void push_clear_of(int defender);
  void roll_ball(const Vec2& velocity, SegmentKind kind, KickReport& report);
  // The kick once the robot stands at its kicking pose: variant, orbit about `pivot`
  // (world frame), contact, roll. `believed` is false for truth-based kicks, which put
  // the robot exactly behind the true ball after the orbit.
  KickReport kick_about(KickStrength strength, double target_bearing, const Vec2& pivot,
                        bool believed);
  // Fouls if the robot's footprint at its current pose touches a defender.
  bool touching_defender_fouls(StepReport& report);
  // The fine stepping of both line-ups: line_up's time, then the robot stands at `spot`.
  StepReport line_up_onto(const Vec2& spot);

  WorldState world_;
  SimConfig config_;
  FootContactConfig foot_contact_;
  double time_limit_s_;
  std::mt19937_64 rng_;
  std::vector<Circle> walk_obstacles_;  // inflated, overlapping ones merged
  Outcome outcome_ = Outcome::kNone;
  int fouls_ = 0;
  int kicks_ = 0;
  int missed_contacts_ = 0;
  std::vector<TrajectorySegment> trajectory_;
  std::vector<SimEvent> events_;
};

}  // namespace cdemo::sim
