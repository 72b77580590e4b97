#include "cdemo/vision/ball_detector.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/geometry/field.hpp"

namespace cdemo::vision {
namespace {

using core::require;

// Blobs looked at per image; the SPL world has one orange object.
constexpr std::size_t kMaxBlobs = 64;

void require_channel(int value, const char* key) {
  require(value >= 0 && value <= 255, key, "must be in [0, 255], got " + std::to_string(value));
}

// Kasa's algebraic circle fit: least squares of x^2 + y^2 + a x + b y + c over the
// points, on coordinates taken about their mean for conditioning.
bool fit_circle(const std::vector<Eigen::Vector2d>& points, Eigen::Vector2d& centre,
                double& radius) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector2d d = p - mean;
    const Eigen::Vector3d row(d.x(), d.y(), 1.0);
    a += row * row.transpose();
    rhs -= row * d.squaredNorm();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
  if (lu.rank() < 3) return false;
  const Eigen::Vector3d abc = lu.solve(rhs);
  const Eigen::Vector2d c(-abc.x() / 2.0, -abc.y() / 2.0);
  const double r2 = c.squaredNorm() - abc.z();
  if (!(r2 > 0.0) || !std::isfinite(r2)) return false;
  centre = c + mean;
  radius = std::sqrt(r2);
  return true;
}

}  // namespace

void BallDetectorConfig::validate() const {
  require(column_step >= 1 && column_step <= 32, "column_step",
          "must be in [1, 32], got " + std::to_string(column_step));
  require(row_step >= 1 && row_step <= 32, "row_step",
          "must be in [1, 32], got " + std::to_string(row_step));
  require_channel(orange_min_red, "orange_min_red");
  require_channel(orange_min_red_minus_green, "orange_min_red_minus_green");
  require_channel(orange_min_red_minus_blue, "orange_min_red_minus_blue");
  require_channel(background_green_min, "background_green_min");
  require_channel(background_green_margin, "background_green_margin");
  require_channel(background_white_min, "background_white_min");
  require_channel(background_white_max_spread, "background_white_max_spread");
  require(min_grid_samples >= 1 && min_grid_samples <= 1000, "min_grid_samples",
          "must be in [1, 1000], got " + std::to_string(min_grid_samples));
  require(min_fit_points >= 3 && min_fit_points <= 1000, "min_fit_points",
          "must be in [3, 1000], got " + std::to_string(min_fit_points));
  require(std::isfinite(radius_tolerance) && radius_tolerance > 0.0 && radius_tolerance < 5.0,
          "radius_tolerance", "must be in (0, 5), got " + std::to_string(radius_tolerance));
  require(std::isfinite(radius_slack_px) && radius_slack_px >= 0.0 && radius_slack_px <= 50.0,
          "radius_slack_px", "must be in [0, 50] pixels, got " + std::to_string(radius_slack_px));
  require(std::isfinite(min_fill) && min_fill >= 0.0 && min_fill <= 1.0, "min_fill",
          "must be in [0, 1], got " + std::to_string(min_fill));
  require(std::isfinite(max_range_m) && max_range_m > 0.0 && max_range_m <= 50.0, "max_range_m",
          "must be in (0, 50] metres, got " + std::to_string(max_range_m));
  require(std::isfinite(centre_sigma_px) && centre_sigma_px > 0.0 && centre_sigma_px <= 50.0,
          "centre_sigma_px", "must be in (0, 50] pixels");
  require(std::isfinite(clipped_centre_sigma_px) && clipped_centre_sigma_px > 0.0 &&
              clipped_centre_sigma_px <= 50.0,
          "clipped_centre_sigma_px", "must be in (0, 50] pixels");
  require(std::isfinite(min_position_sigma_m) && min_position_sigma_m > 0.0 &&
              min_position_sigma_m <= 1.0,
          "min_position_sigma_m", "must be in (0, 1] metres");
}

BallDetector::BallDetector(const CameraModel& camera, BallDetectorConfig config)
    : camera_(camera), config_(config) {
  config_.validate();
  lut_.resize(1 << 15);
  for (int b = 0; b < 32; ++b) {
    for (int g = 0; g < 32; ++g) {
      for (int r = 0; r < 32; ++r) {
        // Classify the centre of each 8-level bin.
        const int cb = b * 8 + 4;
        const int cg = g * 8 + 4;
        const int cr = r * 8 + 4;
        const int hi = std::max({cb, cg, cr});
        const int lo = std::min({cb, cg, cr});
        Class cls = kOther;
        if (cr >= config_.orange_min_red && cr - cg >= config_.orange_min_red_minus_green &&
            cr - cb >= config_.orange_min_red_minus_blue) {
          cls = kOrange;
        } else if ((cg >= config_.background_green_min &&
                    cg - std::max(cb, cr) >= config_.background_green_margin) ||
                   (lo >= config_.background_white_min &&
                    hi - lo <= config_.background_white_max_spread)) {
          cls = kBackground;
        }
        lut_[static_cast<std::size_t>((b << 10) | (g << 5) | r)] = cls;
      }
    }
  }
  grid_width_ =
      (camera_.width() - config_.column_step / 2 + config_.column_step - 1) / config_.column_step;
  grid_height_ =
      (camera_.height() - config_.row_step / 2 + config_.row_step - 1) / config_.row_step;
  grid_.assign(static_cast<std::size_t>(grid_width_) * grid_height_, 0);
  stack_.reserve(grid_.size());
  blobs_.reserve(kMaxBlobs);
  outline_.reserve(4 * static_cast<std::size_t>(camera_.width() + camera_.height()));
  column_top_.assign(static_cast<std::size_t>(camera_.width()), -1);
  column_bottom_.assign(static_cast<std::size_t>(camera_.width()), -1);
}

bool BallDetector::is_orange(const Bgr& colour) const {
  return lut_[static_cast<std::size_t>(colour_table_index(colour.b, colour.g, colour.r))] ==
         kOrange;
}

void BallDetector::mark_grid(const cv::Mat& image, const CameraPose& pose) {
  std::fill(grid_.begin(), grid_.end(), std::uint8_t{0});
  // Everything lower than the camera, the ball included, lies below the horizon.
  const double horizon = camera_.horizon_row(pose);
  const int first_row =
      std::clamp(static_cast<int>(std::floor((horizon - config_.row_step / 2) / config_.row_step)),
                 0, grid_height_);
  // Locals, not members, in the loop: the grid cells are bytes, which may alias any
  // member, so the compiler would reload the step, width and table at every cell.
  const int step = config_.column_step;
  const int width = grid_width_;
  const std::uint8_t* lut = lut_.data();
  const int last_u = (width - 1) * step + step / 2;
  for (int gy = first_row; gy < grid_height_; ++gy) {
    const int v = gy * config_.row_step + config_.row_step / 2;
    const std::uint8_t* pixel = image.ptr<std::uint8_t>(v) + 3 * (step / 2);
    std::uint8_t* cells = grid_.data() + static_cast<std::size_t>(gy) * width;
    // A pixel read as a word takes the next pixel's first byte too, so the row's last
    // pixel, if the grid has it, is read byte by byte.
    const int packed = last_u + 1 < image.cols ? width : width - 1;
    int gx = 0;
    for (; gx < packed; ++gx, pixel += 3 * step) {
      std::uint32_t bgrx = 0;
      std::memcpy(&bgrx, pixel, sizeof bgrx);  // one load; the fourth byte is ignored
      cells[gx] = lut[static_cast<std::size_t>(colour_table_index_packed(bgrx))] == kOrange ? 1 : 0;
    }
    for (; gx < width; ++gx, pixel += 3 * step) {
      cells[gx] =
          lut[static_cast<std::size_t>(colour_table_index(pixel[0], pixel[1], pixel[2]))] == kOrange
              ? 1
              : 0;
    }
  }
}

void BallDetector::find_blobs() {
  blobs_.clear();
  constexpr std::uint8_t kVisited = 2;
  const std::uint8_t* cells = grid_.data();
  for (std::size_t start = 0; start < grid_.size(); ++start) {
    // Most cells are not orange: memchr skips them many at a time.
    const void* next = std::memchr(cells + start, 1, grid_.size() - start);
    if (next == nullptr) break;
    start = static_cast<std::size_t>(static_cast<const std::uint8_t*>(next) - cells);
    // Flood fill over 4-neighbours; the ball is convex, so diagonals add nothing.
    int gx0 = grid_width_;
    int gx1 = -1;
    int gy0 = grid_height_;
    int gy1 = -1;
    int count = 0;
    stack_.clear();
    stack_.push_back(static_cast<int>(start));
    grid_[start] = kVisited;
    while (!stack_.empty()) {
      const int cell = stack_.back();
      stack_.pop_back();
      const int gx = cell % grid_width_;
      const int gy = cell / grid_width_;
      ++count;
      gx0 = std::min(gx0, gx);
      gx1 = std::max(gx1, gx);
      gy0 = std::min(gy0, gy);
      gy1 = std::max(gy1, gy);
      auto visit = [&](int x, int y) {
        if (x < 0 || y < 0 || x >= grid_width_ || y >= grid_height_) return;
        const auto i = static_cast<std::size_t>(y) * grid_width_ + x;
        if (grid_[i] != 1) return;
        grid_[i] = kVisited;
        stack_.push_back(static_cast<int>(i));
      };
      visit(gx - 1, gy);
      visit(gx + 1, gy);
      visit(gx, gy - 1);
      visit(gx, gy + 1);
    }
    if (count < config_.min_grid_samples || blobs_.size() >= kMaxBlobs) continue;
    // The blob's pixels reach at most one grid step beyond its outermost samples.
    const int cs = config_.column_step;
    const int rs = config_.row_step;
    Blob blob;
    blob.grid_samples = count;
    blob.u0 = std::max(0, gx0 * cs + cs / 2 - cs + 1);
    blob.u1 = std::min(camera_.width(), gx1 * cs + cs / 2 + cs);
    blob.v0 = std::max(0, gy0 * rs + rs / 2 - rs + 1);
    blob.v1 = std::min(camera_.height(), gy1 * rs + rs / 2 + rs);
    blobs_.push_back(blob);
  }
}

std::optional<BallDetector::Circle> BallDetector::fit_blob(const cv::Mat& image, const Blob& blob) {
  const int width = camera_.width();
  const int height = camera_.height();
  std::fill(column_top_.begin() + blob.u0, column_top_.begin() + blob.u1, -1);
  outline_.clear();
  int pixels = 0;
  int candidates = 0;
  int left = width;
  int right = -1;
  int top = height;
  int bottom = -1;
  // Row ends of the orange run give outline points on the left and right; the column
  // ends are collected on the way and give the top and bottom.
  for (int v = blob.v0; v < blob.v1; ++v) {
    const std::uint8_t* row = image.ptr<std::uint8_t>(v);
    int first = -1;
    int last = -1;
    for (int u = blob.u0; u < blob.u1; ++u) {
      if (class_of(row + 3 * u) != kOrange) continue;
      ++pixels;
      if (first < 0) first = u;
      last = u;
      auto& t = column_top_[static_cast<std::size_t>(u)];
      if (t < 0) t = v;
      column_bottom_[static_cast<std::size_t>(u)] = v;
    }
    if (first < 0) continue;
    left = std::min(left, first);
    right = std::max(right, last);
    top = std::min(top, v);
    bottom = std::max(bottom, v);
    candidates += 2;
    if (first > 0 && class_of(row + 3 * (first - 1)) == kBackground) {
      outline_.emplace_back(first, v + 0.5);
    }
    if (last + 1 < width && class_of(row + 3 * (last + 1)) == kBackground) {
      outline_.emplace_back(last + 1, v + 0.5);
    }
  }
  if (pixels == 0) return std::nullopt;
  for (int u = blob.u0; u < blob.u1; ++u) {
    const int t = column_top_[static_cast<std::size_t>(u)];
    if (t < 0) continue;
    const int b = column_bottom_[static_cast<std::size_t>(u)];
    candidates += 2;
    if (t > 0 && class_of(image.ptr<std::uint8_t>(t - 1) + 3 * u) == kBackground) {
      outline_.emplace_back(u + 0.5, t);
    }
    if (b + 1 < height && class_of(image.ptr<std::uint8_t>(b + 1) + 3 * u) == kBackground) {
      outline_.emplace_back(u + 0.5, b + 1);
    }
  }
  Circle circle;
  circle.pixels = pixels;
  circle.outline_points = static_cast<int>(outline_.size());
  // A few noisy or hidden outline points are normal; a tenth means the ball is cut.
  circle.clipped = static_cast<int>(outline_.size()) < candidates * 9 / 10;
  if (circle.outline_points < config_.min_fit_points ||
      !fit_circle(outline_, circle.centre, circle.radius)) {
    circle.centre = Eigen::Vector2d((left + right + 1) / 2.0, (top + bottom + 1) / 2.0);
    circle.radius = std::max(right + 1 - left, bottom + 1 - top) / 2.0;
    circle.outline_points = 0;
  }
  return circle;
}

std::optional<BallPercept> BallDetector::to_percept(const Circle& circle,
                                                    const CameraPose& pose) const {
  const double r = geometry::kBallRadius;
  const Eigen::Vector3d ray = camera_.pixel_ray(pose, circle.centre.x(), circle.centre.y());
  const double drop = pose.position.z() - r;  // camera above the plane of the ball centre
  if (!(ray.z() < -1e-3) || !(drop > 0.0)) return std::nullopt;
  const Eigen::Vector3d centre = pose.position + ray * (drop / -ray.z());
  const Eigen::Vector3d in_camera = pose.world_from_optical.transpose() * (centre - pose.position);
  if (!(in_camera.z() > 1e-3)) return std::nullopt;
  BallPercept percept;
  percept.pixel = circle.centre;
  percept.radius_px = circle.radius;
  percept.expected_radius_px = camera_.fx() * r / in_camera.z();
  percept.pixels = circle.pixels;
  percept.outline_points = circle.outline_points;
  percept.clipped = circle.clipped;
  const double expected = percept.expected_radius_px;
  if (std::abs(circle.radius - expected) >
      config_.radius_tolerance * expected + config_.radius_slack_px) {
    return std::nullopt;
  }
  const double disc = std::numbers::pi * expected * expected;
  if (!circle.clipped && circle.pixels < config_.min_fill * disc) return std::nullopt;
  percept.position = geometry::to_local(pose.robot, centre.head<2>());
  percept.distance = percept.position.norm();
  percept.bearing = std::atan2(percept.position.y(), percept.position.x());
  if (percept.distance > config_.max_range_m) return std::nullopt;
  // One pixel of error moves the point (d^2 + h^2) / (h f) along the ground away from
  // the camera and (its range) / f across.
  const double sigma_px =
      circle.clipped ? config_.clipped_centre_sigma_px : config_.centre_sigma_px;
  const Eigen::Vector2d away = centre.head<2>() - pose.position.head<2>();
  const double ground = away.norm();
  const double slant2 = ground * ground + drop * drop;
  const double sigma_radial =
      std::max(config_.min_position_sigma_m, sigma_px * slant2 / (drop * camera_.fy()));
  const double sigma_across =
      std::max(config_.min_position_sigma_m, sigma_px * std::sqrt(slant2) / camera_.fx());
  const double direction =
      (ground > 1e-9 ? std::atan2(away.y(), away.x()) : pose.yaw) - pose.robot.heading;
  const Eigen::Vector2d e(std::cos(direction), std::sin(direction));
  const Eigen::Vector2d n(-e.y(), e.x());
  percept.covariance = sigma_radial * sigma_radial * e * e.transpose() +
                       sigma_across * sigma_across * n * n.transpose();
  return percept;
}

std::optional<BallPercept> BallDetector::detect(const cv::Mat& image, const CameraPose& pose) {
  if (image.empty() || image.type() != CV_8UC3 || image.cols != camera_.width() ||
      image.rows != camera_.height()) {
    throw std::invalid_argument(
        "BallDetector::detect: expected a " + std::to_string(camera_.width()) + "x" +
        std::to_string(camera_.height()) + " CV_8UC3 image, got " + std::to_string(image.cols) +
        "x" + std::to_string(image.rows) + " of type " + std::to_string(image.type()));
  }
  mark_grid(image, pose);
  find_blobs();
  std::optional<BallPercept> best;
  for (const Blob& blob : blobs_) {
    const auto circle = fit_blob(image, blob);
    if (!circle) continue;
    auto percept = to_percept(*circle, pose);
    if (percept && (!best || percept->pixels > best->pixels)) best = percept;
  }
  return best;
}

}  // namespace cdemo::vision
