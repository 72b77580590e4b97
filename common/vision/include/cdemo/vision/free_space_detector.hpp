#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/free_space.hpp"
#include "cdemo/vision/camera.hpp"
#include "cdemo/vision/colour.hpp"

namespace cdemo::vision {

// Visual-sonar free-space detection (paper Section III-B), tuned to the simulated camera's
// Palette (cdemo/vision/renderer.hpp).
struct FreeSpaceConfig {
  int column_step = 5;  // scan every 5th column (the middle one of each 5-pixel strip)
  int row_step = 2;     // and every 2nd pixel along it, bottom up
  // Non-green, non-white samples (not necessarily consecutive) within one non-green run
  // that make it an obstacle; 2 keeps single noisy pixels from ending the free space.
  int min_obstacle_samples = 2;
  // A white run whose ground extent (forward distance covered on the ground plane) grows
  // beyond this is a white object standing up, not a field line. Lines are 5 cm wide;
  // 0.3 m leaves room for lines seen at a slant and for the penalty marks.
  double max_line_extent_m = 0.3;
  // ...unless it is narrower than this across the row: a line seen lengthwise is long on
  // the ground but still only 5 cm wide. Such runs are probed sideways, at most
  // max_line_probe_px pixels each way.
  double max_line_width_m = 0.15;
  int max_line_probe_px = 64;
  // Colour classes on 8-bit BGR; green wins over white.
  int green_min = 60;         // G at least
  int green_margin = 25;      // G - max(R, B) at least
  int white_min = 160;        // every channel at least
  int white_max_spread = 60;  // max channel - min channel at most
  // The ball is what the robot dribbles, so by default it does not end free space.
  bool ball_is_obstacle = false;
  // Over carpet, read every other sample when the next but one is green too: the one
  // between is green or a one-sample run between greens, which never ends free space
  // (with min_obstacle_samples >= 2 it has too few non-green samples, and a one-sample
  // white run has no ground extent). The output is identical, with about half the
  // reads; false reads every sample (the reference the tests compare with).
  bool skip_isolated_samples = true;

  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

enum class PixelClass : std::uint8_t { kGreen, kWhite, kOther };

enum class ScanEnd : std::uint8_t {
  kObstacle,   // a non-green block starts here
  kFreeToTop,  // green (or field lines) up to the top of the image
  kNoGreen,    // no green pixel on the whole scanline: fully occupied
};

// The end of free space along one scanline, in the robot frame.
struct ScanPoint {
  int column = 0;    // image column scanned
  double row = 0.0;  // continuous image row of the end point
  ScanEnd end = ScanEnd::kFreeToTop;
  double bearing = 0.0;   // radians, 0 straight ahead, positive left
  double distance = 0.0;  // metres from the robot origin; +inf for kFreeToTop, 0 for kNoGreen
};

// Scans one image. Allocation-free after construction; not thread-safe.
class FreeSpaceDetector {
 public:
  // Throws core::ConfigError for an invalid config.
  explicit FreeSpaceDetector(const CameraModel& camera, FreeSpaceConfig config = {});

  // `image` must be a CV_8UC3 BGR image of the camera's size (std::invalid_argument
  // otherwise). `pose` is where the camera was: ground points are converted to the frame
  // of pose.robot, so a pose_in_robot_frame() pose needs no knowledge of the true pose.
  // The span stays valid until the next call.
  std::span<const ScanPoint> detect(const cv::Mat& image, const CameraPose& pose);

  [[nodiscard]] PixelClass classify(const Bgr& colour) const;
  [[nodiscard]] int scanline_count() const { return static_cast<int>(columns_.size()); }
  [[nodiscard]] const FreeSpaceConfig& config() const { return config_; }
  [[nodiscard]] const CameraModel& camera() const { return camera_; }

 private:
  void update_depths(const CameraPose& pose);
  // Whether the white run through `column` on this image row is narrower than a line.
  [[nodiscard]] bool narrow_white(const std::uint8_t* row, int column, std::size_t sample) const;

  CameraModel camera_;
  FreeSpaceConfig config_;
  std::vector<std::uint8_t> lut_;  // PixelClass by 5-bit-per-channel BGR
  std::vector<int> columns_;       // scanned columns
  std::vector<int> rows_;          // sampled rows, bottom first
  std::vector<double> depths_;     // forward ground distance of each sampled row
  std::vector<double> across_;     // ground metres per column on each sampled row
  double depth_pitch_ = 1e9;       // pose the depth table was built for
  double depth_height_ = -1.0;
  // Scans one column; returns the sample index where the obstacle's non-green run
  // starts, kFreeToTopSample, or kNoGreenSample.
  [[nodiscard]] int scan_column(const cv::Mat& image, std::size_t column) const;
  std::vector<ScanPoint> points_;
};

// What finish() puts in slots that no scan point fell into.
enum class UncoveredSlots {
  kNearestCovered,  // the distance of the nearest covered slot (the smaller on a tie)
  kMaxRange,        // optimistic: free up to max range
};

// Merges the scans of one head pan into the decision core's N-slot model: each slot gets
// the nearest free-space end point whose bearing falls in it, capped at max_range_m
// (kFreeToTop counts as max range, kNoGreen as 0).
//   acc.begin(); for each head angle: acc.add_frame(image, pose); slots = acc.finish();
class FreeSpaceAccumulator {
 public:
  // Throws core::ConfigError for an invalid config.
  FreeSpaceAccumulator(const CameraModel& camera, const core::DecisionConfig& decision,
                       FreeSpaceConfig config = {},
                       UncoveredSlots uncovered = UncoveredSlots::kNearestCovered);

  void begin();
  // Detects free space in one frame and merges it; returns the frame's scan points.
  std::span<const ScanPoint> add_frame(const cv::Mat& image, const CameraPose& pose);
  void add_points(std::span<const ScanPoint> points);
  // Slot distances, slot 0 the rightmost. With no frame at all every slot is max range.
  [[nodiscard]] std::vector<float> finish() const;
  // The same into `out` (resized to N), for callers that keep the buffer.
  void finish(std::vector<float>& out) const;
  [[nodiscard]] bool covered(int slot) const;
  [[nodiscard]] int frame_count() const { return frames_; }
  [[nodiscard]] const core::SlotFan& fan() const { return fan_; }
  [[nodiscard]] FreeSpaceDetector& detector() { return detector_; }

 private:
  FreeSpaceDetector detector_;
  core::SlotFan fan_;
  double max_range_;
  UncoveredSlots uncovered_;
  std::vector<double> nearest_;  // +inf where not covered
  int frames_ = 0;
};

// Five head pans of a scan covering the 180 degrees in front: -72, -36, 0, 36, 72 degrees;
// with the 47.8 degree field of view they reach +-95.9 degrees.
inline constexpr std::array<double, 5> kScanPans = {-1.2566370614359172, -0.6283185307179586, 0.0,
                                                    0.6283185307179586, 1.2566370614359172};
// Head tilt for a free-space scan: the image then spans 0.69 m to ~17 m ahead on the ground.
inline constexpr double kScanTilt = 0.3490658503988659;  // 20 degrees

}  // namespace cdemo::vision
