#include "cdemo/sim/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "cdemo/core/free_space.hpp"

namespace cdemo::sim {
namespace {

constexpr double kPi = std::numbers::pi;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// The fan's rays: bearings -pi/2 + k * step for k = 0..count-1, relative to the viewpoint.
class RayFan {
 public:
  RayFan(const Pose2& viewpoint, double requested_step)
      : origin_(viewpoint.position()), heading_(viewpoint.heading) {
    intervals_ = std::max(1, static_cast<int>(std::lround(kPi / requested_step)));
    step_ = kPi / intervals_;
    dist_.assign(static_cast<std::size_t>(intervals_) + 1, 0.0);
  }

  [[nodiscard]] int count() const { return intervals_ + 1; }
  [[nodiscard]] double bearing(int k) const { return -kPi / 2.0 + step_ * k; }
  [[nodiscard]] Vec2 direction(int k) const { return unit_vector(heading_ + bearing(k)); }
  [[nodiscard]] const Vec2& origin() const { return origin_; }
  [[nodiscard]] double relative_bearing(const Vec2& point) const {
    const Vec2 d = point - origin_;
    return normalize_angle(std::atan2(d.y(), d.x()) - heading_);
  }
  double& dist(int k) { return dist_[static_cast<std::size_t>(k)]; }

  // Ray indices whose bearing lies in [lo, hi] (relative, within the front half).
  void range(double lo, double hi, int& first, int& last) const {
    first = std::max(0, static_cast<int>(std::floor((lo + kPi / 2.0) / step_)));
    last = std::min(intervals_, static_cast<int>(std::ceil((hi + kPi / 2.0) / step_)));
  }

 private:
  Vec2 origin_;
  double heading_;
  int intervals_ = 1;
  double step_ = 0.0;
  std::vector<double> dist_;
};

void cast_circle(RayFan& fan, const Vec2& centre, double radius) {
  const Vec2 f = fan.origin() - centre;
  const double range = f.norm();
  int first = 0;
  int last = fan.count() - 1;
  if (range > radius) {
    const double c = fan.relative_bearing(centre);
    const double half = std::asin(radius / range);
    if (c - half > kPi / 2.0 || c + half < -kPi / 2.0) return;  // wholly behind
    fan.range(c - half, c + half, first, last);
  }
  for (int k = first; k <= last; ++k) {
    const Vec2 u = fan.direction(k);
    const double b = f.dot(u);
    const double cterm = f.squaredNorm() - radius * radius;
    double t = 0.0;
    if (cterm > 0.0) {
      const double disc = b * b - cterm;
      if (disc < 0.0) continue;
      t = -b - std::sqrt(disc);
      if (t < 0.0) continue;
    }
    fan.dist(k) = std::min(fan.dist(k), t);
  }
}

void cast_segment(RayFan& fan, const Vec2& a, const Vec2& b) {
  const double ba = fan.relative_bearing(a);
  const double bb = fan.relative_bearing(b);
  double lo = std::min(ba, bb);
  double hi = std::max(ba, bb);
  int first = 0;
  int last = fan.count() - 1;
  if (hi - lo <= kPi) fan.range(lo, hi, first, last);  // else it wraps behind: test all
  const Vec2 e = b - a;
  const Vec2 w = a - fan.origin();
  for (int k = first; k <= last; ++k) {
    const Vec2 u = fan.direction(k);
    const double denom = cross(u, e);
    if (std::abs(denom) < 1e-12) continue;
    const double t = cross(w, e) / denom;
    const double s = cross(w, u) / denom;
    if (t >= 0.0 && s >= 0.0 && s <= 1.0) fan.dist(k) = std::min(fan.dist(k), t);
  }
}

double positive_mod(double angle) {
  double a = std::fmod(angle, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a;
}

}  // namespace

core::ObservedState observe_truth(const WorldState& world, const core::DecisionConfig& config,
                                  const Pose2& viewpoint, double ray_step) {
  if (!(ray_step > 0.0) || ray_step > kPi / 8.0) {
    throw std::invalid_argument("observe_truth: ray_step must be in (0, pi/8], got " +
                                std::to_string(ray_step));
  }
  const core::SlotFan slots(config.slot_count);
  const FieldGeometry& f = world.field;
  RayFan fan(viewpoint, ray_step);

  // The end of the green carpet bounds every ray.
  const double cx = f.half_length() + f.line_width / 2.0 + f.carpet_border;
  const double cy = f.half_width() + f.line_width / 2.0 + f.carpet_border;
  const Vec2 p = viewpoint.position();
  for (int k = 0; k < fan.count(); ++k) {
    const Vec2 u = fan.direction(k);
    double t = config.max_range_m;
    if (u.x() > 1e-12) t = std::min(t, (cx - p.x()) / u.x());
    if (u.x() < -1e-12) t = std::min(t, (-cx - p.x()) / u.x());
    if (u.y() > 1e-12) t = std::min(t, (cy - p.y()) / u.y());
    if (u.y() < -1e-12) t = std::min(t, (-cy - p.y()) / u.y());
    fan.dist(k) = std::max(0.0, t);
  }
  for (const Defender& d : world.defenders) cast_circle(fan, d.position, world.body.radius);
  for (const double side : {1.0, -1.0}) {
    // Each goal: two posts, two side nets and the back net.
    const double line = side * f.half_length();
    const double back = side * (f.half_length() + f.goal_depth);
    const double half = f.goal_width / 2.0;
    cast_circle(fan, Vec2(line, half), f.goal_post_radius);
    cast_circle(fan, Vec2(line, -half), f.goal_post_radius);
    cast_segment(fan, Vec2(line, half), Vec2(back, half));
    cast_segment(fan, Vec2(line, -half), Vec2(back, -half));
    cast_segment(fan, Vec2(back, -half), Vec2(back, half));
  }

  core::ObservedState state;
  const auto n = static_cast<std::size_t>(config.slot_count);
  state.slot_dist.assign(n, static_cast<float>(config.max_range_m));
  state.goal_flags.assign(n, 0);

  const double right_post = fan.relative_bearing(f.opponent_right_post());
  const double left_post = fan.relative_bearing(f.opponent_left_post());
  double goal_lo = right_post;
  double goal_width = positive_mod(left_post - right_post);
  if (goal_width > kPi) {  // seen from behind the goal line
    goal_lo = left_post;
    goal_width = 2.0 * kPi - goal_width;
  }
  for (int i = 0; i < slots.count(); ++i) {
    const double lo = slots.lower_edge(i);
    const double hi = lo + slots.width();
    int first = 0;
    int last = 0;
    fan.range(lo, hi, first, last);
    // range() rounds outwards; keep only rays inside the sector (with float slack).
    double nearest = config.max_range_m;
    for (int k = first; k <= last; ++k) {
      const double b = fan.bearing(k);
      if (b < lo - 1e-9 || b > hi + 1e-9) continue;
      nearest = std::min(nearest, fan.dist(k));
    }
    state.slot_dist[static_cast<std::size_t>(i)] = static_cast<float>(nearest);
    bool overlaps = false;
    for (const double shift : {-2.0 * kPi, 0.0, 2.0 * kPi}) {
      const double a = goal_lo + shift;
      overlaps = overlaps || (a < hi && a + goal_width > lo);
    }
    state.goal_flags[static_cast<std::size_t>(i)] = overlaps ? 1 : 0;
  }
  const Vec2 to_goal = f.opponent_goal_centre() - p;
  state.goal_angle = static_cast<float>(fan.relative_bearing(f.opponent_goal_centre()));
  state.goal_dist = static_cast<float>(to_goal.norm());
  return state;
}

}  // namespace cdemo::sim
