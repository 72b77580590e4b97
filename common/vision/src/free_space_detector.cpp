#include "cdemo/vision/free_space_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace cdemo::vision {
namespace {

using core::require;

constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr int kFreeToTopSample = -1;
constexpr int kNoGreenSample = -2;

int validated_slot_count(const core::DecisionConfig& decision) {
  decision.validate();
  return decision.slot_count;
}

}  // namespace

void FreeSpaceConfig::validate() const {
  require(column_step >= 1 && column_step <= 64, "column_step",
          "must be in [1, 64], got " + std::to_string(column_step));
  require(row_step >= 1 && row_step <= 16, "row_step",
          "must be in [1, 16], got " + std::to_string(row_step));
  require(min_obstacle_samples >= 1 && min_obstacle_samples <= 64, "min_obstacle_samples",
          "must be in [1, 64], got " + std::to_string(min_obstacle_samples));
  require(std::isfinite(max_line_extent_m) && max_line_extent_m > 0.0 && max_line_extent_m <= 5.0,
          "max_line_extent_m",
          "must be in (0, 5] metres, got " + std::to_string(max_line_extent_m));
  require(std::isfinite(max_line_width_m) && max_line_width_m > 0.0 && max_line_width_m <= 2.0,
          "max_line_width_m", "must be in (0, 2] metres, got " + std::to_string(max_line_width_m));
  require(max_line_probe_px >= 1 && max_line_probe_px <= 1024, "max_line_probe_px",
          "must be in [1, 1024], got " + std::to_string(max_line_probe_px));
  require(green_min >= 0 && green_min <= 255, "green_min", "must be in [0, 255]");
  require(green_margin >= 1 && green_margin <= 255, "green_margin", "must be in [1, 255]");
  require(white_min >= 0 && white_min <= 255, "white_min", "must be in [0, 255]");
  require(white_max_spread >= 0 && white_max_spread <= 255, "white_max_spread",
          "must be in [0, 255]");
}

FreeSpaceDetector::FreeSpaceDetector(const CameraModel& camera, FreeSpaceConfig config)
    : camera_(camera), config_(config) {
  config_.validate();
  lut_.resize(1 << 15);
  for (int b = 0; b < 32; ++b) {
    for (int g = 0; g < 32; ++g) {
      for (int r = 0; r < 32; ++r) {
        // Classify the centre of each 8-level bin.
        const Bgr c{static_cast<std::uint8_t>(b * 8 + 4), static_cast<std::uint8_t>(g * 8 + 4),
                    static_cast<std::uint8_t>(r * 8 + 4)};
        const int hi = std::max({c.b, c.g, c.r});
        const int lo = std::min({c.b, c.g, c.r});
        PixelClass cls = PixelClass::kOther;
        if (c.g >= config_.green_min && c.g - std::max(c.b, c.r) >= config_.green_margin) {
          cls = PixelClass::kGreen;
        } else if (lo >= config_.white_min && hi - lo <= config_.white_max_spread) {
          cls = PixelClass::kWhite;
        } else if (!config_.ball_is_obstacle && c.r >= 170 && c.g >= 40 && c.g <= 170 &&
                   c.b <= 80 && c.r - c.g >= 70) {
          cls = PixelClass::kGreen;  // orange ball: free, see ball_is_obstacle
        }
        lut_[static_cast<std::size_t>((b << 10) | (g << 5) | r)] = static_cast<std::uint8_t>(cls);
      }
    }
  }
  for (int u = config_.column_step / 2; u < camera_.width(); u += config_.column_step) {
    columns_.push_back(u);
  }
  for (int v = camera_.height() - 1; v >= 0; v -= config_.row_step) rows_.push_back(v);
  depths_.resize(rows_.size());
  across_.resize(rows_.size());
  const std::size_t n = columns_.size();
  points_.resize(n);
}

PixelClass FreeSpaceDetector::classify(const Bgr& colour) const {
  return static_cast<PixelClass>(
      lut_[static_cast<std::size_t>(colour_table_index(colour.b, colour.g, colour.r))]);
}

void FreeSpaceDetector::update_depths(const CameraPose& pose) {
  const double height = pose.position.z();
  if (pose.pitch == depth_pitch_ && height == depth_height_) return;
  // With no roll every pixel of a row meets the ground at the same forward distance
  // from the camera: h / tan(pitch + atan((v - cy) / fy)), by the tangent sum formula.
  const double tan_pitch = std::tan(pose.pitch);
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    const double tan_row = (rows_[k] + 0.5 - camera_.cy()) / camera_.fy();
    const double num = tan_pitch + tan_row;
    const double den = 1.0 - tan_pitch * tan_row;
    // Below the horizon the depression angle lies in (0, pi/2]: tan > 0, or den <= 0 past vertical.
    depths_[k] = (num > 1e-9 && den > 0.0) ? height * den / num : (num > 0.0 ? 0.0 : kInf);
    // Along a row the ground point moves t / fx per column, t = h / (sin p + tan_row cos p).
    const double down = std::sin(pose.pitch) + tan_row * std::cos(pose.pitch);
    across_[k] = down > 1e-9 ? height / (camera_.fx() * down) : kInf;
  }
  depth_pitch_ = pose.pitch;
  depth_height_ = height;
}

bool FreeSpaceDetector::narrow_white(const std::uint8_t* row, int column,
                                     std::size_t sample) const {
  const double per_px = across_[sample];
  if (!std::isfinite(per_px)) return false;
  const int limit =
      std::min(config_.max_line_probe_px, static_cast<int>(config_.max_line_width_m / per_px));
  auto white = [&](int u) {
    const std::uint8_t* p = row + 3 * u;
    return static_cast<PixelClass>(
               lut_[static_cast<std::size_t>(colour_table_index(p[0], p[1], p[2]))]) ==
           PixelClass::kWhite;
  };
  int width = 1;
  // A run that reaches the image border could be wider than it looks: not narrow.
  for (int u = column - 1;; --u) {
    if (u < 0) return false;
    if (!white(u)) break;
    if (++width > limit) return false;
  }
  for (int u = column + 1;; ++u) {
    if (u >= camera_.width()) return false;
    if (!white(u)) break;
    if (++width > limit) return false;
  }
  return true;
}

int FreeSpaceDetector::scan_column(const cv::Mat& image, std::size_t column) const {
  const int samples = static_cast<int>(rows_.size());
  const int u = columns_[column];
  const std::uint8_t* bottom = image.ptr<std::uint8_t>(rows_.front()) + 3 * u;
  const std::ptrdiff_t step = -static_cast<std::ptrdiff_t>(image.step[0]) * config_.row_step;
  const std::uint8_t* lut = lut_.data();
  // Every scanned column but possibly the last leaves a byte after its pixel within the
  // row, so the pixel can be loaded as one 32-bit word (colour_table_index_packed).
  const bool packed = 3 * u + 4 <= 3 * image.cols;
  auto class_of = [&](const std::uint8_t* p) {
    if (packed) {
      std::uint32_t word = 0;
      std::memcpy(&word, p, sizeof word);
      return static_cast<PixelClass>(lut[colour_table_index_packed(word)]);
    }
    return static_cast<PixelClass>(lut[colour_table_index(p[0], p[1], p[2])]);
  };
  auto class_at = [&](int k) { return class_of(bottom + step * k); };
  auto row_at = [&](int k) { return bottom + step * k - 3 * u; };
  const double max_extent = config_.max_line_extent_m;
  // FreeSpaceConfig::skip_isolated_samples says why stepping by two over carpet is exact.
  const int stride = config_.skip_isolated_samples && config_.min_obstacle_samples >= 2 ? 2 : 1;
  bool seen_green = false;
  int k = 0;
  while (true) {
    // Most samples are carpet: skip them in a tight loop.
    const int green_from = k;
    if (k < samples && class_at(k) == PixelClass::kGreen) {
      // Invariant: sample k is green (at p).
      const std::uint8_t* p = bottom + step * k;
      const std::ptrdiff_t jump = step * stride;
      while (k + stride < samples && class_of(p + jump) == PixelClass::kGreen) {
        k += stride;
        p += jump;
      }
      ++k;
      while (k < samples && class_at(k) == PixelClass::kGreen) ++k;
    }
    seen_green = seen_green || k > green_from;
    if (k == samples) return seen_green ? kFreeToTopSample : kNoGreenSample;
    const int run_start = k;
    int wide_start = -1;
    int other = 0;
    bool obstacle = false;
    for (; k < samples; ++k) {
      const PixelClass cls = class_at(k);
      if (cls == PixelClass::kGreen) break;
      if (cls == PixelClass::kOther) {
        if (++other >= config_.min_obstacle_samples) {
          obstacle = true;
          break;
        }
        continue;
      }
      const double depth = depths_[static_cast<std::size_t>(k)];
      if (!(depth - depths_[static_cast<std::size_t>(run_start)] > max_extent)) continue;
      // Too long on the ground for a line crossing the view: a line seen lengthwise
      // (narrow across), or something white standing up (wide over a long stretch).
      if (narrow_white(row_at(k), u, static_cast<std::size_t>(k))) {
        wide_start = -1;
        continue;
      }
      if (wide_start < 0) wide_start = k;
      if (!std::isfinite(depth) ||
          depth - depths_[static_cast<std::size_t>(wide_start)] > max_extent) {
        obstacle = true;
        break;
      }
    }
    if (obstacle) {
      if (seen_green) return run_start;
      // An obstacle covers the bottom of the image: the scanline is fully occupied
      // unless it has green somewhere above.
      for (++k; k < samples; ++k) {
        if (class_at(k) == PixelClass::kGreen) return 0;
      }
      return kNoGreenSample;
    }
    if (k == samples) return seen_green ? kFreeToTopSample : kNoGreenSample;
  }
}

std::span<const ScanPoint> FreeSpaceDetector::detect(const cv::Mat& image, const CameraPose& pose) {
  if (image.empty() || image.type() != CV_8UC3 || image.cols != camera_.width() ||
      image.rows != camera_.height()) {
    throw std::invalid_argument(
        "FreeSpaceDetector::detect: expected a " + std::to_string(camera_.width()) + "x" +
        std::to_string(camera_.height()) + " CV_8UC3 image, got " + std::to_string(image.cols) +
        "x" + std::to_string(image.rows) + " of type " + std::to_string(image.type()));
  }
  update_depths(pose);
  const std::size_t n = columns_.size();
  const geometry::Pose2& robot = pose.robot;
  const double cos_h = std::cos(robot.heading);
  const double sin_h = std::sin(robot.heading);
  const Eigen::Matrix3d& r = pose.world_from_optical;
  const double half_step = 0.5 * config_.row_step;
  for (std::size_t c = 0; c < n; ++c) {
    const int start = scan_column(image, c);
    ScanPoint& point = points_[c];
    point.column = columns_[c];
    const double u = columns_[c] + 0.5;
    point.distance = kInf;
    point.end = ScanEnd::kFreeToTop;  // also when an obstacle starts above the horizon
    if (start == kNoGreenSample) {
      point.end = ScanEnd::kNoGreen;
      point.row = rows_.front() + 0.5;
      point.distance = 0.0;
    } else if (start == kFreeToTopSample) {
      point.row = rows_.back() + 0.5;
    } else {
      // The edge lies between the last green sample and the first non-green one.
      point.row = start == 0 ? rows_.front() + 0.5
                             : std::min(rows_[static_cast<std::size_t>(start)] + 0.5 + half_step,
                                        static_cast<double>(camera_.height()));
    }
    // The ray through the end point, without normalising: only its direction matters.
    const Eigen::Vector3d ray = r * Eigen::Vector3d((u - camera_.cx()) / camera_.fx(),
                                                    (point.row - camera_.cy()) / camera_.fy(), 1.0);
    double wx = ray.x();
    double wy = ray.y();
    if (start >= 0 && ray.z() < -1e-3 * ray.norm()) {
      const double t = -pose.position.z() / ray.z();
      wx = pose.position.x() + t * ray.x() - robot.x;
      wy = pose.position.y() + t * ray.y() - robot.y;
      point.end = ScanEnd::kObstacle;
      point.distance = std::sqrt(wx * wx + wy * wy);
    }
    // Into the robot frame.
    point.bearing = std::atan2(-sin_h * wx + cos_h * wy, cos_h * wx + sin_h * wy);
  }
  return {points_.data(), n};
}

FreeSpaceAccumulator::FreeSpaceAccumulator(const CameraModel& camera,
                                           const core::DecisionConfig& decision,
                                           FreeSpaceConfig config, UncoveredSlots uncovered)
    : detector_(camera, config),
      fan_(validated_slot_count(decision)),
      max_range_(decision.max_range_m),
      uncovered_(uncovered),
      nearest_(static_cast<std::size_t>(decision.slot_count), kInf) {}

void FreeSpaceAccumulator::begin() {
  std::fill(nearest_.begin(), nearest_.end(), kInf);
  frames_ = 0;
}

std::span<const ScanPoint> FreeSpaceAccumulator::add_frame(const cv::Mat& image,
                                                           const CameraPose& pose) {
  const auto points = detector_.detect(image, pose);
  add_points(points);
  return points;
}

void FreeSpaceAccumulator::add_points(std::span<const ScanPoint> points) {
  for (const ScanPoint& p : points) {
    const int slot = fan_.slot_of(p.bearing);
    if (slot < 0) continue;
    const double d = std::min(p.distance, max_range_);
    double& nearest = nearest_[static_cast<std::size_t>(slot)];
    nearest = std::min(nearest, d);
  }
  ++frames_;
}

bool FreeSpaceAccumulator::covered(int slot) const {
  if (slot < 0 || slot >= fan_.count()) return false;
  return std::isfinite(nearest_[static_cast<std::size_t>(slot)]);
}

void FreeSpaceAccumulator::finish(std::vector<float>& out) const {
  const int n = fan_.count();
  out.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    double d = nearest_[static_cast<std::size_t>(i)];
    if (!std::isfinite(d)) {
      d = max_range_;
      if (uncovered_ == UncoveredSlots::kNearestCovered) {
        for (int offset = 1; offset < n; ++offset) {
          const double right =
              i - offset >= 0 ? nearest_[static_cast<std::size_t>(i - offset)] : kInf;
          const double left =
              i + offset < n ? nearest_[static_cast<std::size_t>(i + offset)] : kInf;
          const double best = std::min(left, right);
          if (std::isfinite(best)) {
            d = best;
            break;
          }
        }
      }
    }
    out[static_cast<std::size_t>(i)] = static_cast<float>(std::clamp(d, 0.0, max_range_));
  }
}

std::vector<float> FreeSpaceAccumulator::finish() const {
  std::vector<float> out;
  finish(out);
  return out;
}

}  // namespace cdemo::vision
