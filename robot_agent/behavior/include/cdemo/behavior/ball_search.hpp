#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cdemo/geometry/pose2.hpp"

// How the robot looks for a ball it does not see: an escalating ladder of head sweeps
// and body moves that cannot loop in one place (docs/simulation.md, "Ball search").
//
// Real Nao teams search the same way: B-Human's head control sweeps at a tilt chosen so
// that both cameras together cover the ground from the feet outwards, and its search card
// turns the body after a sweep that found nothing; HULKs walk to a search position while
// looking around. On the 2010 Nao (36.8 degree vertical view per camera) no single tilt
// covers the ground without a gap between the two images, so the ladder sweeps at more
// than one tilt before it turns, and moves to another spot once it has looked all round:
// a ball hidden behind a defender's legs, or lying in a blind band, is seen from there.
namespace cdemo::behavior {

struct BallSearchConfig {
  // Head pans of one sweep: out to the Nao's yaw limit, so that with the 47.8 degree view a
  // sweep covers +-143 degrees and only the +-37 degrees behind need a turn. A sweep starts
  // at the pan nearest the hint (ahead without one), runs out to that side's end, then
  // covers the other side.
  std::vector<double> pans = {-2.0857, -1.4, -0.7, 0.0, 0.7, 1.4, 2.0857};
  // Head tilts read at each pan, in order, until the ball is seen. At 0.35 the bottom
  // camera sees the ground 0.15-0.55 m ahead and the top one from 0.69 m; at 0.15 the
  // bottom camera sees 0.25-0.84 m and the top one from 1.04 m. Together they leave no
  // gap from the robot's feet (its body ends 0.15 m out) to the far goal.
  std::vector<double> tilts = {0.35, 0.15};
  // Turn after a sweep that found nothing: half a turn brings the back into view.
  double turn_rad = 3.14159265358979323846;
  // Turns at one spot before the robot moves to another: one half turn has shown it
  // every direction from here.
  int turns_per_spot = 1;
  // The sweep after a half turn reads only the pans up to this: the sweep before it saw
  // out to +-143 degrees, so only the +-37 degrees that were behind are new.
  double after_turn_max_pan = 0.7;
  // The spot to move to: on a circle of this radius about the last believed ball,
  // a quarter of the way round from the robot (circling the ball shows what a defender
  // hid). With no belief at all: sideways by side_step_m, then as far the other way
  // (a defender between robot and ball no longer hides it), then field points seen from
  // the robot's own pose estimate, as HULKs' search walks to search positions.
  double vantage_radius_m = 0.7;
  double side_step_m = 0.6;
  std::vector<geometry::Vec2> field_spots = {
      {1.5, 0.0}, {0.0, 0.0}, {1.5, 1.2}, {1.5, -1.2}, {-1.2, 0.0}};

  void validate() const;  // throws std::invalid_argument naming the field
};

// One sweep: the head stops, each read with both cameras at each tilt.
struct SearchSweep {
  std::vector<double> pans;
  std::vector<double> tilts;
};

// What the body does after a sweep that saw nothing.
struct SearchMove {
  enum class Kind { kNone, kTurn, kWalk };
  Kind kind = Kind::kNone;
  double turn_rad = 0.0;    // kTurn
  geometry::Pose2 walk_to;  // kWalk, robot frame
  std::string description;  // for the trace: "turn 3.14 rad", "circle the last ball", ...
};

class BallSearch {
 public:
  explicit BallSearch(BallSearchConfig config = {});

  // A new trial: no hint, the ladder at its first rung.
  void reset();
  // The ball was found: the next search starts at the first rung again.
  void found();
  // Where the ball is believed to be (robot frame), e.g. the last estimate before it was
  // lost, or where a kick should have sent it. The first sweep starts towards it, and
  // the ladder circles it when it moves.
  void set_hint(const geometry::Vec2& ball);
  [[nodiscard]] const std::optional<geometry::Vec2>& hint() const { return hint_; }
  // The robot moved by `odometry` (its new pose in the frame it started in).
  void moved(const geometry::Pose2& odometry);

  // The next sweep of the ladder.
  [[nodiscard]] SearchSweep next_sweep() const;
  // The sweep found nothing: what the body does now, and the ladder climbs. `pose` is
  // the robot's own estimate of its pose on the field (for the field spots).
  [[nodiscard]] SearchMove after_miss(const geometry::Pose2& pose);

  // Sweeps since the ball was last found (or the trial began); the rung's name.
  [[nodiscard]] int sweeps() const { return sweeps_; }
  [[nodiscard]] int spots_visited() const { return spots_; }
  [[nodiscard]] std::string_view rung() const;
  [[nodiscard]] const BallSearchConfig& config() const { return config_; }

 private:
  [[nodiscard]] SearchMove next_spot(const geometry::Pose2& pose);

  BallSearchConfig config_;
  std::optional<geometry::Vec2> hint_;
  int turns_here_ = 0;
  int sweeps_ = 0;
  int spots_ = 0;
  int circled_ = 0;      // spots visited round the current hint
  int blind_spots_ = 0;  // spots visited with no hint
};

}  // namespace cdemo::behavior
