#include "cdemo/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cdemo/core/decision_config.hpp"

namespace cdemo::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kHeadYawLimit = 2.0857;  // Nao head yaw range, rad
constexpr int kMaxDetourDepth = 6;

double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 < 1e-18) return (p - a).norm();
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Smallest t in [0, 1] where |a + t (b - a) - c| = r, entering from outside; -1 if none.
double segment_entry(const Vec2& a, const Vec2& b, const Vec2& c, double r) {
  const Vec2 d = b - a;
  const Vec2 f = a - c;
  if (f.squaredNorm() < r * r) return -1.0;  // starts inside: no entry
  const double qa = d.squaredNorm();
  if (qa < 1e-18) return -1.0;
  const double qb = 2.0 * f.dot(d);
  const double qc = f.squaredNorm() - r * r;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return -1.0;
  const double t = (-qb - std::sqrt(disc)) / (2.0 * qa);
  return (t >= 0.0 && t <= 1.0) ? t : -1.0;
}

double positive_mod(double angle) {
  double a = std::fmod(angle, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a;
}

}  // namespace

std::string_view to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kNone:
      return "running";
    case Outcome::kGoal:
      return "goal";
    case Outcome::kOwnGoal:
      return "own goal";
    case Outcome::kOut:
      return "out";
    case Outcome::kMissed:
      return "missed";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "unknown";
}

bool is_terminal(Outcome outcome) { return outcome != Outcome::kNone; }

std::string_view to_string(KickStrength strength) {
  return strength == KickStrength::kStrong ? "strong" : "weak";
}

std::string_view to_string(KickVariant variant) {
  switch (variant) {
    case KickVariant::kForward:
      return "forward";
    case KickVariant::kSideLeft:
      return "side left";
    case KickVariant::kSideRight:
      return "side right";
  }
  return "unknown";
}

void FootContactConfig::validate() const {
  auto check = [](double value, double hi, const char* key) {
    if (!std::isfinite(value) || value < 0.0 || value > hi) {
      throw core::ConfigError(
          std::string("foot_contact.") + key,
          "must be in [0, " + std::to_string(hi) + "], got " + std::to_string(value));
    }
  };
  check(toe_radius, 0.5, "toe_radius");
  check(max_across, 0.5, "max_across");
  check(max_short, 0.5, "max_short");
  check(max_long, 0.5, "max_long");
  check(late_distance_loss, 1.0, "late_distance_loss");
  if (max_long <= 0.0) throw core::ConfigError("foot_contact.max_long", "must be positive");
}

Simulator::Simulator(WorldState world, const SimConfig& config, std::uint64_t seed,
                     double time_limit_s, FootContactConfig foot_contact)
    : world_(std::move(world)),
      config_(config),
      foot_contact_(foot_contact),
      time_limit_s_(time_limit_s),
      rng_(seed) {
  config_.validate();
  foot_contact_.validate();
  if (!std::isfinite(time_limit_s) || time_limit_s <= 0.0) {
    throw std::invalid_argument("Simulator: time_limit_s must be positive, got " +
                                std::to_string(time_limit_s));
  }
  auto finite = [](const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); };
  if (!finite(world_.attacker.position()) || !std::isfinite(world_.attacker.heading) ||
      !finite(world_.ball) || !finite(world_.ball_replacement) || !std::isfinite(world_.time_s)) {
    throw std::invalid_argument("Simulator: attacker, ball and time must be finite");
  }
  // Inflated footprints; overlapping ones are merged into an enclosing circle so that
  // the detour never threads a gap too narrow for the robot.
  const double inflated = 2.0 * world_.body.radius + config_.walk.avoid_margin;
  for (const Defender& d : world_.defenders) {
    if (!finite(d.position)) throw std::invalid_argument("Simulator: defender position not finite");
    walk_obstacles_.push_back({d.position, inflated});
  }
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < walk_obstacles_.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < walk_obstacles_.size() && !merged; ++j) {
        const Circle& a = walk_obstacles_[i];
        const Circle& b = walk_obstacles_[j];
        const double d = (b.centre - a.centre).norm();
        if (d >= a.radius + b.radius) continue;
        Circle joined;
        if (d + b.radius <= a.radius) {
          joined = a;
        } else if (d + a.radius <= b.radius) {
          joined = b;
        } else {
          joined.radius = (d + a.radius + b.radius) / 2.0;
          joined.centre = a.centre + (joined.radius - a.radius) * (b.centre - a.centre) / d;
        }
        walk_obstacles_[i] = joined;
        walk_obstacles_.erase(walk_obstacles_.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
      }
    }
  }
}

double Simulator::gauss(double sd) {
  if (config_.noiseless || sd <= 0.0) return 0.0;
  return std::normal_distribution<double>(0.0, sd)(rng_);
}

bool Simulator::advance(double seconds) {
  if (finished()) return false;
  if (world_.time_s + seconds >= time_limit_s_) {
    world_.time_s = time_limit_s_;
    set_outcome(Outcome::kTimeout, world_.ball);
    return false;
  }
  world_.time_s += seconds;
  return true;
}

bool Simulator::wait(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) {
    throw std::invalid_argument("Simulator::wait: seconds must be non-negative");
  }
  return advance(seconds);
}

void Simulator::set_outcome(Outcome outcome, const Vec2& where) {
  if (finished()) return;
  outcome_ = outcome;
  EventKind kind = EventKind::kTimeout;
  switch (outcome) {
    case Outcome::kGoal:
      kind = EventKind::kGoal;
      break;
    case Outcome::kOwnGoal:
      kind = EventKind::kOwnGoal;
      break;
    case Outcome::kOut:
      kind = EventKind::kOut;
      break;
    case Outcome::kMissed:
      kind = EventKind::kMissed;
      break;
    case Outcome::kTimeout:
      kind = EventKind::kTimeout;
      break;
    case Outcome::kNone:
      return;
  }
  events_.push_back({kind, world_.time_s, where});
}

void Simulator::foul(const Vec2& where) {
  ++fouls_;
  events_.push_back({EventKind::kFoul, world_.time_s, where});
  if (config_.record_trajectory) {
    trajectory_.push_back({SegmentKind::kReplacement,
                           {world_.ball, world_.ball_replacement},
                           world_.time_s,
                           world_.time_s});
  }
  world_.ball = world_.ball_replacement;
  world_.ball_velocity = Vec2::Zero();
}

int Simulator::first_touch(const Vec2& a, const Vec2& b, double& fraction) const {
  const double touch = 2.0 * world_.body.radius;
  int best = -1;
  fraction = 2.0;
  for (std::size_t i = 0; i < world_.defenders.size(); ++i) {
    const double t = segment_entry(a, b, world_.defenders[i].position, touch);
    if (t >= 0.0 && t < fraction) {
      fraction = t;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void Simulator::push_clear_of(int defender) {
  const Vec2 c = world_.defenders[static_cast<std::size_t>(defender)].position;
  Vec2 away = world_.attacker.position() - c;
  if (away.norm() < 1e-9) away = -unit_vector(world_.attacker.heading);
  // A referee would move the robot clear; 2 cm beyond touching.
  const Vec2 p = c + away.normalized() * (2.0 * world_.body.radius + 0.02);
  world_.attacker.x = p.x();
  world_.attacker.y = p.y();
}

std::vector<Vec2> Simulator::plan_path(const Vec2& from, const Vec2& to) const {
  std::vector<Vec2> path{from};
  detour(from, to, 0, path);
  return path;
}

void Simulator::detour(const Vec2& from, const Vec2& to, int depth, std::vector<Vec2>& out) const {
  // The obstacle entered first on the way; circles holding either end cannot be
  // avoided and are left to the touch check (their members are tried instead).
  const double inflated = 2.0 * world_.body.radius + config_.walk.avoid_margin;
  std::vector<Circle> candidates;
  for (const Circle& c : walk_obstacles_) {
    const bool holds_end =
        (from - c.centre).norm() < c.radius * 0.999 || (to - c.centre).norm() < c.radius * 0.999;
    if (!holds_end) {
      candidates.push_back(c);
      continue;
    }
    if (c.radius <= inflated * 1.0001) continue;  // a single defender
    for (const Defender& d : world_.defenders) {
      if ((d.position - c.centre).norm() + inflated > c.radius * 1.0001) continue;
      const Circle member{d.position, inflated};
      if ((from - member.centre).norm() < inflated * 0.999 ||
          (to - member.centre).norm() < inflated * 0.999) {
        continue;
      }
      candidates.push_back(member);
    }
  }
  const Circle* hit = nullptr;
  double best_t = 2.0;
  for (const Circle& c : candidates) {
    if (distance_to_segment(c.centre, from, to) >= c.radius * 0.999) continue;
    const double t = (c.centre - from).dot(to - from);
    if (t < best_t || hit == nullptr) {
      best_t = t;
      hit = &c;
    }
  }
  if (hit == nullptr || depth >= kMaxDetourDepth) {
    out.push_back(to);
    return;
  }
  const Circle c = *hit;
  const Vec2 pa = from - c.centre;
  const Vec2 pb = to - c.centre;
  const double alpha_a = std::atan2(pa.y(), pa.x());
  const double alpha_b = std::atan2(pb.y(), pb.x());
  const double beta_a = std::acos(std::min(1.0, c.radius / pa.norm()));
  const double beta_b = std::acos(std::min(1.0, c.radius / pb.norm()));
  const double ccw_in = alpha_a + beta_a;
  const double ccw_sweep = positive_mod((alpha_b - beta_b) - ccw_in);
  const double cw_in = alpha_a - beta_a;
  const double cw_sweep = positive_mod(cw_in - (alpha_b + beta_b));
  const bool ccw = ccw_sweep <= cw_sweep;
  const double start = ccw ? ccw_in : cw_in;
  const double sweep = ccw ? ccw_sweep : cw_sweep;
  const int pieces = std::max(1, static_cast<int>(std::ceil(sweep / (kPi / 6.0))));
  const double step = sweep / pieces;
  // Chords between waypoints on this radius are tangent to the circle.
  const double radius = c.radius * 1.001 / std::cos(step / 2.0);
  Vec2 prev = from;
  for (int k = 0; k <= pieces; ++k) {
    const double angle = start + (ccw ? 1.0 : -1.0) * step * k;
    const Vec2 w = c.centre + radius * unit_vector(angle);
    detour(prev, w, depth + 1, out);
    prev = w;
  }
  detour(prev, to, depth + 1, out);
}

double Simulator::walk_duration(const std::vector<Vec2>& path, double start_heading,
                                double end_heading) const {
  const WalkConfig& w = config_.walk;
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  if (path.size() <= 2 && length < w.omni_range) {
    // Short moves: step sideways/backwards while turning, no turn towards the path.
    const Vec2 d = path.back() - path.front();
    const double c = std::cos(start_heading);
    const double s = std::sin(start_heading);
    const double local_x = c * d.x() + s * d.y();
    const double local_y = -s * d.x() + c * d.y();
    const double translate = std::hypot(local_x / w.forward_speed, local_y / w.sideways_speed);
    const double rotate = std::abs(normalize_angle(end_heading - start_heading)) / w.turn_rate;
    return std::max(translate, rotate);
  }
  double heading = start_heading;
  double t = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec2 d = path[i] - path[i - 1];
    const double len = d.norm();
    if (len < 1e-9) continue;
    const double dir = std::atan2(d.y(), d.x());
    const double turn = std::abs(normalize_angle(dir - heading)) / w.turn_rate;
    // The first turn is made on the spot; later ones while walking.
    t += (i == 1) ? turn + len / w.forward_speed : std::max(turn, len / w.forward_speed);
    heading = dir;
  }
  return t + std::abs(normalize_angle(end_heading - heading)) / w.turn_rate;
}

StepReport Simulator::walk_to(const Pose2& target) {
  StepReport report;
  if (finished()) {
    report.outcome = outcome_;
    return report;
  }
  const double t0 = world_.time_s;
  std::vector<Vec2> path = plan_path(world_.attacker.position(), target.position());
  int touched = -1;
  for (std::size_t i = 1; i < path.size(); ++i) {
    double fraction = 0.0;
    touched = first_touch(path[i - 1], path[i], fraction);
    if (touched >= 0) {
      path[i] = path[i - 1] + fraction * (path[i] - path[i - 1]);
      path.resize(i + 1);
      break;
    }
  }
  double end_heading = target.heading;
  if (touched >= 0 && path.size() >= 2) {
    const Vec2 d = path.back() - path[path.size() - 2];
    if (d.norm() > 1e-9) end_heading = std::atan2(d.y(), d.x());
  }
  const double nominal = walk_duration(path, world_.attacker.heading, end_heading);
  const double factor = std::max(0.5, 1.0 + gauss(config_.walk.time_noise));
  const double duration = nominal * factor + config_.walk.start_stop_s;
  const bool in_time = advance(duration);
  if (config_.record_trajectory) {
    trajectory_.push_back({SegmentKind::kWalk, path, t0, world_.time_s});
  }
  if (!in_time) {
    // Stopped by the clock somewhere on the way; where exactly no longer matters.
    report.duration_s = world_.time_s - t0;
    report.outcome = outcome_;
    return report;
  }
  if (touched >= 0) {
    world_.attacker = Pose2{path.back().x(), path.back().y(), end_heading};
    push_clear_of(touched);
    foul(world_.attacker.position());
    report.fouls = 1;
  } else {
    world_.attacker.x = target.x + gauss(config_.walk.position_noise);
    world_.attacker.y = target.y + gauss(config_.walk.position_noise);
    world_.attacker.heading = normalize_angle(target.heading + gauss(config_.walk.heading_noise));
    for (std::size_t i = 0; i < world_.defenders.size(); ++i) {
      if ((world_.defenders[i].position - world_.attacker.position()).norm() <
          2.0 * world_.body.radius) {
        push_clear_of(static_cast<int>(i));
        foul(world_.attacker.position());
        report.fouls = 1;
        break;
      }
    }
  }
  report.duration_s = world_.time_s - t0;
  report.outcome = outcome_;
  return report;
}

StepReport Simulator::approach_ball() {
  const Vec2 to_ball = world_.ball - world_.attacker.position();
  const double d = to_ball.norm();
  const Vec2 dir = d > 1e-6 ? Vec2(to_ball / d) : unit_vector(world_.attacker.heading);
  const Vec2 spot = world_.ball - config_.approach.behind_distance * dir;
  return walk_to(Pose2{spot.x(), spot.y(), std::atan2(dir.y(), dir.x())});
}

StepReport Simulator::line_up() {
  return line_up_onto(world_.ball -
                      config_.approach.behind_distance * unit_vector(world_.attacker.heading));
}

StepReport Simulator::line_up_onto(const Vec2& spot) {
  StepReport report;
  if (finished()) {
    report.outcome = outcome_;
    return report;
  }
  const double t0 = world_.time_s;
  const LineUpConfig& c = config_.line_up;
  const double duration = std::max(c.min_s, c.mean_s + gauss(c.sd_s));
  if (advance(duration)) {
    const Vec2 from = world_.attacker.position();
    world_.attacker.x = spot.x();
    world_.attacker.y = spot.y();
    if (config_.record_trajectory) {
      trajectory_.push_back({SegmentKind::kWalk, {from, spot}, t0, world_.time_s});
    }
    (void)touching_defender_fouls(report);
  }
  report.duration_s = world_.time_s - t0;
  report.outcome = outcome_;
  return report;
}

StepReport Simulator::pan_head(double pan, double tilt) {
  StepReport report;
  if (finished()) {
    report.outcome = outcome_;
    return report;
  }
  const double t0 = world_.time_s;
  const double target = std::clamp(pan, -kHeadYawLimit, kHeadYawLimit);
  if (advance(std::abs(target - world_.head_pan) / config_.head.pan_speed)) {
    world_.head_pan = target;
    world_.head_tilt = tilt;
  }
  report.duration_s = world_.time_s - t0;
  report.outcome = outcome_;
  return report;
}

StepReport Simulator::scan_free_space(const std::function<void(const WorldState&)>& on_image) {
  StepReport report;
  const double t0 = world_.time_s;
  const HeadConfig& h = config_.head;
  const int n = h.scan_steps;
  for (int i = 0; i < n && !finished(); ++i) {
    const double pan = n == 1 ? 0.0 : h.pan_limit - 2.0 * h.pan_limit * i / (n - 1);
    (void)pan_head(pan, h.scan_tilt);
    if (!advance(h.dwell_s)) break;
    if (on_image) on_image(world_);
  }
  (void)pan_head(0.0, 0.0);
  report.duration_s = world_.time_s - t0;
  report.outcome = outcome_;
  return report;
}

bool Simulator::ball_findable() const {
  const Vec2 d = world_.ball - world_.attacker.position();
  if (d.norm() > config_.head.ball_visible_range) return false;
  if (d.norm() < 1e-6) return true;
  const double bearing = normalize_angle(std::atan2(d.y(), d.x()) - world_.attacker.heading);
  return std::abs(bearing) <= config_.head.pan_limit + config_.head.camera_half_fov;
}

StepReport Simulator::search_ball() {
  StepReport report;
  if (finished()) {
    report.outcome = outcome_;
    return report;
  }
  const double t0 = world_.time_s;
  const HeadConfig& h = config_.head;
  auto bearing_to_ball = [this] {
    const Vec2 d = world_.ball - world_.attacker.position();
    return normalize_angle(std::atan2(d.y(), d.x()) - world_.attacker.heading);
  };
  if (!ball_findable()) {
    // One sweep side to side, then turn towards the ball while tilting the head.
    (void)pan_head(h.pan_limit, 0.0);
    (void)pan_head(-h.pan_limit, 0.0);
    (void)pan_head(0.0, 0.0);
    const double turn = bearing_to_ball();
    if (advance(std::abs(turn) / config_.walk.turn_rate + config_.walk.start_stop_s)) {
      world_.attacker.heading =
          normalize_angle(world_.attacker.heading + turn + gauss(config_.walk.heading_noise));
    }
  }
  const double look = std::clamp(bearing_to_ball(), -h.pan_limit, h.pan_limit);
  (void)pan_head(look, 0.0);
  (void)advance(h.dwell_s);
  report.duration_s = world_.time_s - t0;
  report.outcome = outcome_;
  return report;
}

KickReport Simulator::kick(KickStrength strength, double target_bearing) {
  return kick_about(strength, target_bearing, world_.ball, false);
}

KickReport Simulator::kick_believed(KickStrength strength, double bearing,
                                    const Vec2& believed_ball) {
  if (!std::isfinite(believed_ball.x()) || !std::isfinite(believed_ball.y())) {
    throw std::invalid_argument("Simulator::kick_believed: the believed ball must be finite");
  }
  return kick_about(strength, world_.attacker.heading + bearing,
                    geometry::to_parent(world_.attacker, believed_ball), true);
}

KickReport Simulator::kick_about(KickStrength strength, double target_bearing, const Vec2& pivot,
                                 bool believed) {
  KickReport report;
  report.start = world_.ball;
  report.end = world_.ball;
  report.aimed_bearing = normalize_angle(target_bearing);
  if (finished() || !std::isfinite(target_bearing)) {
    report.outcome = outcome_;
    return report;
  }
  const double t0 = world_.time_s;
  const KickConfig& k = config_.kick;
  const KickVariantConfig& v = strength == KickStrength::kStrong ? k.strong : k.weak;
  const double target = report.aimed_bearing;
  const double relative = normalize_angle(target - world_.attacker.heading);
  double desired_heading = target;
  bool side = false;
  Vec2 swing(1.0, 0.0);  // direction the foot moves, robot frame
  if (std::abs(relative) <= k.forward_max_bearing) {
    report.variant = KickVariant::kForward;
  } else if (std::abs(relative) <= k.side_max_bearing) {
    side = true;
    report.variant = relative > 0.0 ? KickVariant::kSideLeft : KickVariant::kSideRight;
    desired_heading = target - (relative > 0.0 ? kPi / 2.0 : -kPi / 2.0);
    swing = Vec2(0.0, relative > 0.0 ? 1.0 : -1.0);
  } else {
    report.variant = KickVariant::kForward;  // after turning around the ball
  }
  const double orbit = normalize_angle(desired_heading - world_.attacker.heading);
  const double motion = v.motion_s + (side ? k.side_motion_extra_s : 0.0);
  if (!advance(std::abs(orbit) / k.orbit_rate + motion)) {
    report.duration_s = world_.time_s - t0;
    report.outcome = outcome_;
    return report;
  }
  // The robot orbits the ball it aims at: the true one for truth-based kicks, the one it
  // believes in otherwise, and ends behind it along the new heading.
  world_.attacker.heading = normalize_angle(desired_heading);
  const Vec2 spot = pivot - config_.approach.behind_distance * unit_vector(world_.attacker.heading);
  world_.attacker.x = spot.x();
  world_.attacker.y = spot.y();
  for (std::size_t i = 0; i < world_.defenders.size(); ++i) {
    if ((world_.defenders[i].position - spot).norm() < 2.0 * world_.body.radius) {
      // Turning around the ball walked the robot into a defender.
      push_clear_of(static_cast<int>(i));
      foul(world_.attacker.position());
      report.fouls = 1;
      report.end = world_.ball;
      report.duration_s = world_.time_s - t0;
      report.outcome = outcome_;
      return report;
    }
  }
  double direction_sd = v.direction_sd * (side ? k.side_direction_factor : 1.0);
  if (!config_.noiseless &&
      std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < k.misalign_probability) {
    direction_sd *= k.misalign_direction_factor;
  }
  double direction = normalize_angle(target + gauss(direction_sd));
  double distance = std::max(0.05, v.distance_mean + gauss(v.distance_sd)) *
                    (side ? k.side_distance_factor : 1.0);
  if (believed) {
    // Where the foot meets the true ball decides whether, and how, the ball leaves.
    const FootContactConfig& c = foot_contact_;
    report.contact_offset = geometry::to_local(world_.attacker, world_.ball) -
                            Vec2(config_.approach.behind_distance, 0.0);
    const double along = report.contact_offset.dot(swing);
    const double across = report.contact_offset.dot(Vec2(-swing.y(), swing.x()));
    if (std::abs(across) > c.max_across || along < -c.max_short || along > c.max_long) {
      report.touched = false;
      ++missed_contacts_;
      report.duration_s = world_.time_s - t0;
      report.outcome = outcome_;
      return report;
    }
    const double deflection =
        std::asin(std::clamp(across / (c.toe_radius + kBallRadius), -1.0, 1.0));
    direction = normalize_angle(direction + deflection);
    distance *= std::cos(deflection) * std::cos(deflection);
    if (along > 0.0)
      distance *= 1.0 - c.late_distance_loss * (along / c.max_long) * (along / c.max_long);
  }
  report.actual_bearing = direction;
  report.nominal_distance = distance;
  ++kicks_;
  const double speed = std::sqrt(2.0 * config_.ball.rolling_deceleration * distance);
  roll_ball(speed * unit_vector(direction),
            strength == KickStrength::kStrong ? SegmentKind::kShot : SegmentKind::kDribble, report);
  report.duration_s = world_.time_s - t0;
  report.outcome = outcome_;
  return report;
}

bool Simulator::touching_defender_fouls(StepReport& report) {
  for (std::size_t i = 0; i < world_.defenders.size(); ++i) {
    if ((world_.defenders[i].position - world_.attacker.position()).norm() <
        2.0 * world_.body.radius) {
      push_clear_of(static_cast<int>(i));
      foul(world_.attacker.position());
      report.fouls = 1;
      return true;
    }
  }
  return false;
}

StepReport Simulator::walk_relative(const Pose2& target) {
  return walk_to(geometry::compose(world_.attacker, target));
}

StepReport Simulator::turn_in_place(double angle) {
  StepReport report;
  if (finished() || !std::isfinite(angle)) {
    report.outcome = outcome_;
    return report;
  }
  const double t0 = world_.time_s;
  if (advance(std::abs(angle) / config_.walk.turn_rate + config_.walk.start_stop_s)) {
    world_.attacker.heading =
        normalize_angle(world_.attacker.heading + angle + gauss(config_.walk.heading_noise));
  }
  report.duration_s = world_.time_s - t0;
  report.outcome = outcome_;
  return report;
}

StepReport Simulator::look(double pan, double tilt) {
  const double t0 = world_.time_s;
  StepReport report = pan_head(pan, tilt);
  if (!finished()) (void)advance(config_.head.dwell_s);
  report.duration_s = world_.time_s - t0;
  report.outcome = outcome_;
  return report;
}

StepReport Simulator::line_up_to(const Vec2& believed_ball) {
  if (!std::isfinite(believed_ball.x()) || !std::isfinite(believed_ball.y())) {
    StepReport report;
    report.outcome = outcome_;
    return report;
  }
  const Vec2 step(believed_ball.x() - config_.approach.behind_distance, believed_ball.y());
  return line_up_onto(geometry::to_parent(world_.attacker, step));
}

void Simulator::roll_ball(const Vec2& velocity, SegmentKind kind, KickReport& report) {
  const FieldGeometry& f = world_.field;
  const BallConfig& b = config_.ball;
  const double goal_line = f.half_length() + f.line_width / 2.0;
  const double side_line = f.half_width() + f.line_width / 2.0;
  const double inside_posts = f.goal_width / 2.0 - f.goal_post_radius;
  const double post_touch = f.goal_post_radius + kBallRadius;
  const double robot_touch = world_.body.radius + kBallRadius;
  const Vec2 posts[4] = {f.opponent_left_post(), f.opponent_right_post(),
                         Vec2(-f.half_length(), f.goal_width / 2.0),
                         Vec2(-f.half_length(), -f.goal_width / 2.0)};
  TrajectorySegment segment{kind, {world_.ball}, world_.time_s, world_.time_s};
  Vec2 p = world_.ball;
  Vec2 v = velocity;
  double since_record = 0.0;
  bool fouled = false;
  while (v.norm() > b.stop_speed) {
    if (!advance(b.time_step)) break;
    const double s = v.norm();
    const double s_next = std::max(0.0, s - b.rolling_deceleration * b.time_step);
    const Vec2 dir = v / s;
    p += dir * (0.5 * (s + s_next) * b.time_step);
    v = dir * s_next;
    for (const Defender& d : world_.defenders) {
      if ((p - d.position).norm() < robot_touch) {
        fouled = true;
        break;
      }
    }
    if (fouled) break;
    for (const Vec2& post : posts) {
      const Vec2 n = p - post;
      const double dist = n.norm();
      if (dist >= post_touch || dist < 1e-12) continue;
      const Vec2 normal = n / dist;
      p = post + normal * post_touch;
      const double approach = v.dot(normal);
      if (approach < 0.0) v -= (1.0 + b.post_restitution) * approach * normal;
      events_.push_back({EventKind::kPostHit, world_.time_s, p});
      segment.points.push_back(p);
    }
    if (p.x() - kBallRadius > goal_line) {
      set_outcome(std::abs(p.y()) < inside_posts ? Outcome::kGoal : Outcome::kMissed, p);
      break;
    }
    if (p.x() + kBallRadius < -goal_line) {
      set_outcome(std::abs(p.y()) < inside_posts ? Outcome::kOwnGoal : Outcome::kOut, p);
      break;
    }
    if (std::abs(p.y()) - kBallRadius > side_line) {
      set_outcome(Outcome::kOut, p);
      break;
    }
    since_record += b.time_step;
    if (since_record >= b.record_interval_s) {
      segment.points.push_back(p);
      since_record = 0.0;
    }
  }
  if (segment.points.back() != p) segment.points.push_back(p);
  segment.end_s = world_.time_s;
  world_.ball = p;
  world_.ball_velocity = Vec2::Zero();
  report.end = p;
  if (config_.record_trajectory) trajectory_.push_back(std::move(segment));
  if (fouled) {
    foul(p);
    report.fouls += 1;
  }
}

}  // namespace cdemo::sim
