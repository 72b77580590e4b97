#include "cdemo/vision/renderer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cdemo/core/decision_config.hpp"

namespace cdemo::vision {
namespace {

using core::require;

bool same_field(const sim::FieldGeometry& a, const sim::FieldGeometry& b) {
  return a.length == b.length && a.width == b.width && a.line_width == b.line_width &&
         a.carpet_border == b.carpet_border && a.goal_width == b.goal_width &&
         a.goal_depth == b.goal_depth && a.goal_height == b.goal_height &&
         a.goal_post_radius == b.goal_post_radius &&
         a.centre_circle_diameter == b.centre_circle_diameter &&
         a.penalty_box_depth == b.penalty_box_depth && a.penalty_box_width == b.penalty_box_width &&
         a.penalty_mark_distance == b.penalty_mark_distance &&
         a.penalty_mark_size == b.penalty_mark_size;
}

std::uint8_t scale_channel(std::uint8_t value, double gain) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(value * gain), 0L, 255L));
}

Bgr shade(const Bgr& c, double factor) {
  return {scale_channel(c.b, factor), scale_channel(c.g, factor), scale_channel(c.r, factor)};
}

// Polygons are clipped to this far outside the image so that OpenCV's fixed-point
// rasteriser never sees huge coordinates from points close to the near plane.
constexpr double kGuardBandPx = 1024.0;
constexpr double kNearPlaneM = 0.01;
constexpr int kMaxPolygon = 32;

// Fills a convex polygon given in continuous pixel coordinates: pixel (i, j) is painted
// when its centre (i + 0.5, j + 0.5) lies inside. Our own loop rather than
// cv::fillConvexPoly, which copies the points to a heap vector on every call.
void fill_convex(cv::Mat& out, const Eigen::Vector2d* pts, int n, const Bgr& colour) {
  double y_lo = pts[0].y();
  double y_hi = pts[0].y();
  for (int i = 1; i < n; ++i) {
    y_lo = std::min(y_lo, pts[i].y());
    y_hi = std::max(y_hi, pts[i].y());
  }
  const int row_begin = std::max(0, static_cast<int>(std::ceil(y_lo - 0.5)));
  const int row_end = std::min(out.rows, static_cast<int>(std::ceil(y_hi - 0.5)));
  for (int j = row_begin; j < row_end; ++j) {
    const double yc = j + 0.5;
    double x_lo = std::numeric_limits<double>::infinity();
    double x_hi = -x_lo;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d& a = pts[i];
      const Eigen::Vector2d& b = pts[(i + 1) % n];
      if ((a.y() <= yc) == (b.y() <= yc)) continue;  // edge does not cross this row
      const double x = a.x() + (yc - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
    }
    if (!(x_hi > x_lo)) continue;
    const int col_begin = std::max(0, static_cast<int>(std::ceil(x_lo - 0.5)));
    const int col_end = std::min(out.cols, static_cast<int>(std::ceil(x_hi - 0.5)));
    std::uint8_t* p = out.ptr<std::uint8_t>(j) + 3 * col_begin;
    for (int i = col_begin; i < col_end; ++i, p += 3) {
      p[0] = colour.b;
      p[1] = colour.g;
      p[2] = colour.r;
    }
  }
}

// One Sutherland-Hodgman pass: keeps the part of `in` where side(p) >= 0.
template <typename Point, typename Side>
int clip_polygon(const Point* in, int count, Point* out, Side side) {
  int n = 0;
  for (int i = 0; i < count; ++i) {
    const Point& a = in[i];
    const Point& b = in[(i + 1) % count];
    const double sa = side(a);
    const double sb = side(b);
    if (sa >= 0.0) out[n++] = a;
    if ((sa >= 0.0) != (sb >= 0.0)) out[n++] = a + (b - a) * (sa / (sa - sb));
  }
  return n;
}

}  // namespace

void RendererConfig::validate() const {
  require(std::isfinite(texture_resolution_m) && texture_resolution_m >= 0.002 &&
              texture_resolution_m <= 0.1,
          "texture_resolution_m",
          "must be in [0.002, 0.1] metres, got " + std::to_string(texture_resolution_m));
  require(std::isfinite(brightness) && brightness > 0.0 && brightness <= 4.0, "brightness",
          "must be in (0, 4], got " + std::to_string(brightness));
  require(std::isfinite(brightness_jitter) && brightness_jitter >= 0.0 && brightness_jitter < 1.0,
          "brightness_jitter", "must be in [0, 1), got " + std::to_string(brightness_jitter));
  require(std::isfinite(noise_sigma) && noise_sigma >= 0.0 && noise_sigma <= 60.0, "noise_sigma",
          "must be in [0, 60] grey levels, got " + std::to_string(noise_sigma));
  require(std::isfinite(leg_depth_m) && leg_depth_m > 0.0 && leg_depth_m < 1.0, "leg_depth_m",
          "must be in (0, 1) metres");
  require(std::isfinite(torso_depth_m) && torso_depth_m > 0.0 && torso_depth_m < 1.0,
          "torso_depth_m", "must be in (0, 1) metres");
  require(std::isfinite(head_size_m) && head_size_m > 0.0 && head_size_m < 1.0, "head_size_m",
          "must be in (0, 1) metres");
}

Renderer::Renderer(const CameraModel& camera, RendererConfig config)
    : camera_(camera), config_(config), rng_(config.seed) {
  config_.validate();
  const Palette& p = config_.palette;
  auto set = [this](Paint paint, Bgr colour) {
    base_colours_[static_cast<std::size_t>(paint)] = colour;
  };
  set(Paint::kFloor, p.floor);
  set(Paint::kCarpet, p.carpet);
  set(Paint::kLine, p.line);
  set(Paint::kWall, p.wall);
  set(Paint::kYellow, p.yellow_goal);
  set(Paint::kSkyBlue, p.sky_blue_goal);
  set(Paint::kNet, p.net);
  set(Paint::kBall, p.ball);
  set(Paint::kWhite, p.robot_white);
  set(Paint::kGrey, p.robot_grey);
  set(Paint::kPink, p.pink_band);
  set(Paint::kBlue, p.blue_band);
  colours_ = base_colours_;
  if (config_.noise_sigma > 0.0) {
    // One long table of noise, read from a random offset each frame: per-pixel random
    // numbers would cost more than the whole rendering.
    const std::size_t size =
        static_cast<std::size_t>(camera_.width()) * camera_.height() * 3 + 65536;
    noise_.resize(size);
    std::normal_distribution<double> normal(0.0, config_.noise_sigma);
    for (auto& n : noise_)
      n = static_cast<std::int8_t>(std::clamp(std::lround(normal(rng_)), -127L, 127L));
  }
  drawables_.reserve(16);
  build_texture(field_);
}

void Renderer::build_texture(const sim::FieldGeometry& f) {
  const double res = config_.texture_resolution_m;
  const double half_x = f.half_length() + f.carpet_border;
  const double half_y = f.half_width() + f.carpet_border;
  texture_width_ = static_cast<int>(std::ceil(2.0 * half_x / res));
  texture_height_ = static_cast<int>(std::ceil(2.0 * half_y / res));
  texture_x0_ = -half_x;
  texture_y1_ = half_y;
  texture_.assign(static_cast<std::size_t>(texture_width_) * texture_height_,
                  static_cast<std::uint8_t>(Paint::kCarpet));
  const double hw = f.line_width / 2.0;
  const double hl = f.half_length();
  const double hwd = f.half_width();
  const double box_front = hl - f.penalty_box_depth;
  const double box_half = f.penalty_box_width / 2.0;
  const double mark = hl - f.penalty_mark_distance;
  const double mark_half = f.penalty_mark_size / 2.0;
  const double circle_r = f.centre_circle_diameter / 2.0;
  auto is_line = [&](double x, double y) {
    const double ax = std::abs(x);
    const double ay = std::abs(y);
    if (ax <= hl + hw && ay <= hwd + hw && (std::abs(ax - hl) <= hw || std::abs(ay - hwd) <= hw)) {
      return true;  // boundary
    }
    if (ax <= hw && ay <= hwd) return true;                                  // centre line
    if (std::abs(std::hypot(x, y) - circle_r) <= hw) return true;            // centre circle
    if (std::abs(ax - box_front) <= hw && ay <= box_half + hw) return true;  // box front
    if (std::abs(ay - box_half) <= hw && ax >= box_front - hw && ax <= hl) return true;
    if (std::abs(ax - mark) <= mark_half && ay <= hw) return true;  // penalty mark
    if (ay <= mark_half && std::abs(ax - mark) <= hw) return true;
    return false;
  };
  for (int j = 0; j < texture_height_; ++j) {
    const double y = texture_y1_ - (j + 0.5) * res;
    for (int i = 0; i < texture_width_; ++i) {
      const double x = texture_x0_ + (i + 0.5) * res;
      if (is_line(x, y)) {
        texture_[static_cast<std::size_t>(j) * texture_width_ + i] =
            static_cast<std::uint8_t>(Paint::kLine);
      }
    }
  }
  field_ = f;
  have_texture_ = true;
}

void Renderer::update_palette() {
  double gain = config_.brightness;
  if (config_.brightness_jitter > 0.0) {
    std::uniform_real_distribution<double> jitter(-config_.brightness_jitter,
                                                  config_.brightness_jitter);
    gain *= 1.0 + jitter(rng_);
  }
  if (gain == 1.0) {
    colours_ = base_colours_;
    return;
  }
  for (std::size_t i = 0; i < colours_.size(); ++i) colours_[i] = shade(base_colours_[i], gain);
}

void Renderer::render(const sim::WorldState& world, cv::Mat& out) {
  render(world, camera_.pose(world.attacker, world.head_pan, world.head_tilt), out);
}

void Renderer::render(const sim::WorldState& world, const CameraPose& pose, cv::Mat& out) {
  if (!have_texture_ || !same_field(world.field, field_)) build_texture(world.field);
  out.create(camera_.height(), camera_.width(), CV_8UC3);
  update_palette();
  draw_ground(pose, out);

  // Painter's order: far objects first, so nearer ones cover them.
  drawables_.clear();
  const Eigen::Vector2d cam(pose.position.x(), pose.position.y());
  for (std::size_t i = 0; i < world.defenders.size(); ++i) {
    drawables_.push_back(
        {(world.defenders[i].position - cam).squaredNorm(), 0, static_cast<int>(i)});
  }
  drawables_.push_back({(world.ball - cam).squaredNorm(), 1, 0});
  drawables_.push_back({(world.field.opponent_goal_centre() - cam).squaredNorm(), 2, 1});
  drawables_.push_back({(world.field.own_goal_centre() - cam).squaredNorm(), 2, -1});
  std::sort(drawables_.begin(), drawables_.end(),
            [](const Drawable& a, const Drawable& b) { return a.distance2 > b.distance2; });
  for (const Drawable& d : drawables_) {
    switch (d.kind) {
      case 0:
        draw_defender(world.defenders[static_cast<std::size_t>(d.index)], world.body, pose, out);
        break;
      case 1:
        draw_ball(world.ball, pose, out);
        break;
      default:
        draw_goal(world.field, static_cast<double>(d.index), pose, out);
        break;
    }
  }
  if (!noise_.empty()) add_noise(out);
}

void Renderer::draw_ground(const CameraPose& pose, cv::Mat& out) const {
  const int width = camera_.width();
  const Eigen::Matrix3d& r = pose.world_from_optical;
  const Eigen::Vector3d step = r.col(0) / camera_.fx();  // ray change per column
  const double res = config_.texture_resolution_m;
  const Bgr floor = colours_[static_cast<std::size_t>(Paint::kFloor)];
  const Bgr wall = colours_[static_cast<std::size_t>(Paint::kWall)];
  const std::uint8_t* texture = texture_.data();
  const Bgr* colours = colours_.data();
  auto fill = [](std::uint8_t* p, int count, const Bgr& c) {
    for (int i = 0; i < count; ++i, p += 3) {
      p[0] = c.b;
      p[1] = c.g;
      p[2] = c.r;
    }
  };
  // The columns [lo, hi) where a + u * b stays within [0, limit).
  auto inside = [width](double a, double b, double limit, double& lo, double& hi) {
    if (std::abs(b) < 1e-12) {
      if (!(a >= 0.0 && a < limit)) hi = lo;  // empty
      return;
    }
    double u0 = -a / b;
    double u1 = (limit - a) / b;
    if (b < 0.0) std::swap(u0, u1);
    lo = std::max(lo, u0);
    hi = std::min(hi, u1);
    (void)width;
  };
  for (int v = 0; v < camera_.height(); ++v) {
    std::uint8_t* row = out.ptr<std::uint8_t>(v);
    const Eigen::Vector3d ray0 = r * Eigen::Vector3d((0.5 - camera_.cx()) / camera_.fx(),
                                                     (v + 0.5 - camera_.cy()) / camera_.fy(), 1.0);
    if (ray0.z() > -1e-6) {
      fill(row, width, wall);
      continue;
    }
    const double t = -pose.position.z() / ray0.z();
    if (t > 1e4) {
      fill(row, width, floor);
      continue;
    }
    // Texture coordinates of this row's ground points, affine in the column.
    const double tu0 = (pose.position.x() + t * ray0.x() - texture_x0_) / res;
    const double tu_step = t * step.x() / res;
    const double tv0 = (texture_y1_ - (pose.position.y() + t * ray0.y())) / res;
    const double tv_step = -t * step.y() / res;
    double lo = 0.0;
    double hi = width;
    inside(tu0, tu_step, texture_width_, lo, hi);
    inside(tv0, tv_step, texture_height_, lo, hi);
    int begin = 0;
    int end = 0;
    if (hi > lo) {
      begin = static_cast<int>(std::clamp(std::ceil(lo), 0.0, static_cast<double>(width)));
      end = static_cast<int>(std::clamp(std::ceil(hi), 0.0, static_cast<double>(width)));
    }
    if (end <= begin) {
      fill(row, width, floor);
      continue;
    }
    fill(row, begin, floor);
    double tu = tu0 + begin * tu_step;
    double tv = tv0 + begin * tv_step;
    const int max_u = texture_width_ - 1;
    const int max_v = texture_height_ - 1;
    std::uint8_t* p = row + 3 * begin;
    for (int u = begin; u < end; ++u, p += 3) {
      // Rounding at the interval ends may step one texel out; clamp instead of testing.
      const int iu = std::min(static_cast<int>(tu), max_u);
      const int iv = std::min(static_cast<int>(tv), max_v);
      const Bgr& c = colours[texture[iv * texture_width_ + iu]];
      p[0] = c.b;
      p[1] = c.g;
      p[2] = c.r;
      tu += tu_step;
      tv += tv_step;
    }
    fill(row + 3 * end, width - end, floor);
  }
}

void Renderer::fill_world_polygon(const Eigen::Vector3d* corners, int count, const Bgr& colour,
                                  const CameraPose& pose, cv::Mat& out) const {
  if (count < 3 || count > 8) return;
  std::array<Eigen::Vector3d, kMaxPolygon> cam_a;
  std::array<Eigen::Vector3d, kMaxPolygon> cam_b;
  const Eigen::Matrix3d optical_from_world = pose.world_from_optical.transpose();
  for (int i = 0; i < count; ++i) cam_a[i] = optical_from_world * (corners[i] - pose.position);
  int n = clip_polygon(cam_a.data(), count, cam_b.data(),
                       [](const Eigen::Vector3d& p) { return p.z() - kNearPlaneM; });
  if (n < 3) return;
  std::array<Eigen::Vector2d, kMaxPolygon> img_a;
  std::array<Eigen::Vector2d, kMaxPolygon> img_b;
  for (int i = 0; i < n; ++i) {
    img_a[i] = Eigen::Vector2d(camera_.fx() * cam_b[i].x() / cam_b[i].z() + camera_.cx(),
                               camera_.fy() * cam_b[i].y() / cam_b[i].z() + camera_.cy());
  }
  const double x_min = -kGuardBandPx;
  const double y_min = -kGuardBandPx;
  const double x_max = camera_.width() + kGuardBandPx;
  const double y_max = camera_.height() + kGuardBandPx;
  n = clip_polygon(img_a.data(), n, img_b.data(),
                   [x_min](const Eigen::Vector2d& p) { return p.x() - x_min; });
  n = clip_polygon(img_b.data(), n, img_a.data(),
                   [x_max](const Eigen::Vector2d& p) { return x_max - p.x(); });
  n = clip_polygon(img_a.data(), n, img_b.data(),
                   [y_min](const Eigen::Vector2d& p) { return p.y() - y_min; });
  n = clip_polygon(img_b.data(), n, img_a.data(),
                   [y_max](const Eigen::Vector2d& p) { return y_max - p.y(); });
  if (n < 3) return;
  fill_convex(out, img_a.data(), n, colour);
}

void Renderer::draw_box(const Box& box, Paint paint, const CameraPose& pose, cv::Mat& out) const {
  const Eigen::Vector2d forward(std::cos(box.heading), std::sin(box.heading));
  const Eigen::Vector2d left(-forward.y(), forward.x());
  const Bgr base = colours_[static_cast<std::size_t>(paint)];
  auto corner = [&](double sx, double sy, double z) {
    const Eigen::Vector2d p =
        box.centre + sx * box.half_depth * forward + sy * box.half_width * left;
    return Eigen::Vector3d(p.x(), p.y(), z);
  };
  auto visible = [&](const Eigen::Vector3d& normal, const Eigen::Vector3d& on_face) {
    return normal.dot(pose.position - on_face) > 0.0;
  };
  // Vertical faces get a little darker the more they turn away from the field's x axis,
  // so that a box does not look like a flat cut-out.
  for (int side = 0; side < 4; ++side) {
    const double sx = side == 0 ? 1.0 : side == 1 ? -1.0 : 0.0;
    const double sy = side == 2 ? 1.0 : side == 3 ? -1.0 : 0.0;
    const Eigen::Vector2d n2 = sx * forward + sy * left;
    const Eigen::Vector3d normal(n2.x(), n2.y(), 0.0);
    std::array<Eigen::Vector3d, 4> face;
    if (sx != 0.0) {
      face = {corner(sx, -1.0, box.z0), corner(sx, 1.0, box.z0), corner(sx, 1.0, box.z1),
              corner(sx, -1.0, box.z1)};
    } else {
      face = {corner(-1.0, sy, box.z0), corner(1.0, sy, box.z0), corner(1.0, sy, box.z1),
              corner(-1.0, sy, box.z1)};
    }
    if (!visible(normal, face[0])) continue;
    fill_world_polygon(face.data(), 4, shade(base, 0.8 + 0.2 * std::abs(n2.x())), pose, out);
  }
  const bool from_above = pose.position.z() > box.z1;
  const double z = from_above ? box.z1 : box.z0;
  if (from_above || pose.position.z() < box.z0) {
    const std::array<Eigen::Vector3d, 4> cap = {corner(-1.0, -1.0, z), corner(1.0, -1.0, z),
                                                corner(1.0, 1.0, z), corner(-1.0, 1.0, z)};
    fill_world_polygon(cap.data(), 4, base, pose, out);
  }
}

void Renderer::draw_defender(const sim::Defender& defender, const sim::RobotBody& body,
                             const CameraPose& pose, cv::Mat& out) const {
  const double band_bottom = std::clamp(body.waist_band_z, 0.0, body.height);
  const double band_top =
      std::clamp(body.waist_band_z + body.waist_band_height, band_bottom, body.height);
  const double head_bottom = std::clamp(body.height - config_.head_size_m, band_top, body.height);
  const double half_width = body.body_width / 2.0;
  const double half_torso = config_.torso_depth_m / 2.0;
  // Bottom up: with the camera above the waist each part covers the top of the one below.
  const Box legs{defender.position, defender.heading, config_.leg_depth_m / 2.0, half_width, 0.0,
                 band_bottom};
  const Box band{defender.position, defender.heading, half_torso,
                 half_width,        band_bottom,      band_top};
  const Box torso{defender.position, defender.heading, half_torso,
                  half_width,        band_top,         head_bottom};
  const Box head{defender.position,         defender.heading, config_.head_size_m / 2.0,
                 config_.head_size_m / 2.0, head_bottom,      body.height};
  if (legs.z1 > legs.z0) draw_box(legs, Paint::kGrey, pose, out);
  if (band.z1 > band.z0) {
    draw_box(band, defender.band == sim::TeamColour::kPink ? Paint::kPink : Paint::kBlue, pose,
             out);
  }
  if (torso.z1 > torso.z0) draw_box(torso, Paint::kWhite, pose, out);
  if (head.z1 > head.z0) draw_box(head, Paint::kWhite, pose, out);
}

void Renderer::draw_goal(const sim::FieldGeometry& field, double side, const CameraPose& pose,
                         cv::Mat& out) const {
  const bool yellow = (side > 0.0) == config_.opponent_goal_yellow;
  const Paint paint = yellow ? Paint::kYellow : Paint::kSkyBlue;
  const double line_x = side * field.half_length();
  const double back_x = side * (field.half_length() + field.goal_depth);
  const double half = field.goal_width / 2.0;
  const double r = field.goal_post_radius;
  const double h = field.goal_height;
  const Bgr net = colours_[static_cast<std::size_t>(Paint::kNet)];
  const std::array<Eigen::Vector3d, 4> back = {
      Eigen::Vector3d(back_x, -half, 0.0), Eigen::Vector3d(back_x, half, 0.0),
      Eigen::Vector3d(back_x, half, h), Eigen::Vector3d(back_x, -half, h)};
  fill_world_polygon(back.data(), 4, net, pose, out);
  for (double s : {-1.0, 1.0}) {
    const std::array<Eigen::Vector3d, 4> wing = {
        Eigen::Vector3d(line_x, s * half, 0.0), Eigen::Vector3d(back_x, s * half, 0.0),
        Eigen::Vector3d(back_x, s * half, h), Eigen::Vector3d(line_x, s * half, h)};
    fill_world_polygon(wing.data(), 4, shade(net, 0.85), pose, out);
  }
  draw_box(Box{{line_x, 0.0}, 0.0, r, half + r, h - 2.0 * r, h}, paint, pose, out);
  for (double s : {-1.0, 1.0}) {
    draw_box(Box{{line_x, s * half}, 0.0, r, r, 0.0, h}, paint, pose, out);
  }
}

void Renderer::draw_ball(const Eigen::Vector2d& ball, const CameraPose& pose, cv::Mat& out) const {
  // A sphere's outline in a pinhole image is the projection of the circle where the
  // cone of rays from the optical centre touches it: an ellipse, stretched away from the
  // image centre. That circle lies r^2 / d towards the camera from the ball's centre,
  // with radius r * sqrt(1 - r^2 / d^2), across the line of sight.
  const double r = geometry::kBallRadius;
  const Eigen::Vector3d centre(ball.x(), ball.y(), r);
  const Eigen::Vector3d to_camera = pose.position - centre;
  const double d = to_camera.norm();
  if (d <= r * 1.01) return;  // the camera is inside the ball
  const Eigen::Vector3d axis = to_camera / d;
  const Eigen::Vector3d ring_centre = centre + axis * (r * r / d);
  const double ring_radius = r * std::sqrt(1.0 - (r * r) / (d * d));
  // Two directions across the line of sight.
  const Eigen::Vector3d helper =
      std::abs(axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d e1 = axis.cross(helper).normalized();
  const Eigen::Vector3d e2 = axis.cross(e1);
  constexpr int kSides = 32;
  std::array<Eigen::Vector2d, kSides> points;
  for (int i = 0; i < kSides; ++i) {
    const double a = 2.0 * std::numbers::pi * i / kSides;
    const Eigen::Vector3d p = ring_centre + ring_radius * (std::cos(a) * e1 + std::sin(a) * e2);
    // Balls reaching behind the near plane are under the camera, never in view of it.
    const auto pixel = camera_.project_unbounded(pose, p, kNearPlaneM);
    if (!pixel) return;
    if (std::abs(pixel->x()) > kGuardBandPx + camera_.width() ||
        std::abs(pixel->y()) > kGuardBandPx + camera_.height()) {
      return;
    }
    points[static_cast<std::size_t>(i)] = *pixel;
  }
  fill_convex(out, points.data(), kSides, colours_[static_cast<std::size_t>(Paint::kBall)]);
}

void Renderer::add_noise(cv::Mat& out) {
  const std::size_t row_bytes = static_cast<std::size_t>(out.cols) * 3;
  std::uniform_int_distribution<std::size_t> offset_of(0, 65535);
  const std::int8_t* noise = noise_.data() + offset_of(rng_);
  for (int v = 0; v < out.rows; ++v, noise += row_bytes) {
    std::uint8_t* p = out.ptr<std::uint8_t>(v);
    for (std::size_t i = 0; i < row_bytes; ++i) {
      p[i] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(p[i]) + noise[i], 0, 255));
    }
  }
}

}  // namespace cdemo::vision
