#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "cdemo/geometry/pose2.hpp"
#include "cdemo/vision/camera.hpp"
#include "cdemo/vision/colour.hpp"

// The orange ball in one camera image (paper Sections II-C, III-C): colour segmentation
// on a scan grid, blob analysis, a circle fit to the blob's outline, and the ball centre
// projected to the ground with the camera model. Robot-side code: it sees only the image
// and the camera pose.
namespace cdemo::vision {

struct BallDetectorConfig {
  // The scan grid: every column_step-th column and every row_step-th row. A ball 5 m
  // away is 8 px across, so it still falls on two columns and four rows of the grid.
  int column_step = 4;
  int row_step = 2;
  // Orange on 8-bit BGR: red at least orange_min_red, and red above green and blue by
  // the margins. The pink waist bands (red and blue both high) and the yellow goal
  // (red and green both high) fail the margins.
  int orange_min_red = 120;
  int orange_min_red_minus_green = 60;
  int orange_min_red_minus_blue = 120;
  // What counts as ball-against-background at the outline: carpet green or line white,
  // with the free-space detector's thresholds. Other colours next to the blob (a robot's
  // legs, a goal post) mean the outline is hidden there, and those points are not fitted.
  int background_green_min = 60;
  int background_green_margin = 25;
  int background_white_min = 160;
  int background_white_max_spread = 60;
  // Grid samples a blob needs before it is looked at in full resolution.
  int min_grid_samples = 2;
  // Outline points (row and column ends next to carpet or line) for the circle fit;
  // with fewer the blob's bounding box gives the circle.
  int min_fit_points = 6;
  // Size sanity: the fitted radius against the radius a ball would have at the
  // distance its centre projects to, |r - r_expected| <= tolerance * r_expected + slack.
  double radius_tolerance = 0.35;
  double radius_slack_px = 1.5;
  // An unclipped blob holds at least this fraction of the expected disc's pixels.
  double min_fill = 0.5;
  double max_range_m = 6.0;  // percepts farther than this are refused
  // Error of the fitted centre, in pixels, for the percept's covariance; larger when
  // part of the outline is cut by the image border or hidden by an obstacle.
  double centre_sigma_px = 0.7;
  double clipped_centre_sigma_px = 2.5;
  double min_position_sigma_m = 0.004;  // floor of the percept's standard deviation

  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

// One ball seen in one image.
struct BallPercept {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // fitted centre of the outline
  double radius_px = 0.0;                           // fitted radius
  double expected_radius_px = 0.0;                  // a ball's radius at that distance
  int pixels = 0;                                   // orange pixels of the blob
  int outline_points = 0;                           // used by the fit
  bool clipped = false;  // part of the outline at the image border or next to an obstacle
  // Ball centre on the ground in the frame of CameraPose::robot (the robot frame for a
  // CameraModel::pose_in_robot_frame() pose).
  geometry::Vec2 position = geometry::Vec2::Zero();
  double distance = 0.0;                                     // |position|
  double bearing = 0.0;                                      // atan2 of position
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  // of position, m^2
};

// Finds the ball in an image. Allocation-free after the first images of a size; not
// thread-safe: one detector per thread.
class BallDetector {
 public:
  // Throws core::ConfigError for an invalid config.
  explicit BallDetector(const CameraModel& camera, BallDetectorConfig config = {});

  // `image` must be a CV_8UC3 BGR image of the camera's size (std::invalid_argument
  // otherwise). Returns the best blob that passes the sanity checks (the one with the
  // most pixels), or nullopt.
  [[nodiscard]] std::optional<BallPercept> detect(const cv::Mat& image, const CameraPose& pose);

  [[nodiscard]] bool is_orange(const Bgr& colour) const;
  // Orange blobs of the last image before the sanity checks (for tests and figures).
  [[nodiscard]] int blob_count() const { return static_cast<int>(blobs_.size()); }
  [[nodiscard]] const BallDetectorConfig& config() const { return config_; }
  [[nodiscard]] const CameraModel& camera() const { return camera_; }

 private:
  enum Class : std::uint8_t { kBackground = 0, kOrange = 1, kOther = 2 };
  struct Blob {
    int grid_samples = 0;
    int u0 = 0, u1 = 0, v0 = 0, v1 = 0;  // pixel window [u0, u1) x [v0, v1)
  };
  struct Circle {
    Eigen::Vector2d centre;
    double radius;
    int pixels;
    int outline_points;
    bool clipped;
  };

  void mark_grid(const cv::Mat& image, const CameraPose& pose);
  void find_blobs();
  [[nodiscard]] std::optional<Circle> fit_blob(const cv::Mat& image, const Blob& blob);
  [[nodiscard]] std::optional<BallPercept> to_percept(const Circle& circle,
                                                      const CameraPose& pose) const;
  [[nodiscard]] Class class_of(const std::uint8_t* p) const {
    return static_cast<Class>(lut_[static_cast<std::size_t>(colour_table_index(p[0], p[1], p[2]))]);
  }

  CameraModel camera_;
  BallDetectorConfig config_;
  std::vector<std::uint8_t> lut_;  // Class by 5-bit-per-channel BGR
  int grid_width_ = 0;
  int grid_height_ = 0;
  std::vector<std::uint8_t> grid_;  // 1 orange, 0 not, 2 visited; row 0 at the top
  std::vector<int> stack_;          // flood fill
  std::vector<Blob> blobs_;
  std::vector<Eigen::Vector2d> outline_;
  std::vector<int> column_top_;
  std::vector<int> column_bottom_;
};

}  // namespace cdemo::vision
