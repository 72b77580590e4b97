#pragma once

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <span>

#include "cdemo/sim/world_state.hpp"
#include "cdemo/vision/free_space_detector.hpp"

// Hand-placed worlds for the vision tests.
namespace cdemo::vision::test_scenes {

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

inline sim::WorldState world_at(double x, double y, double heading) {
  sim::WorldState w;
  w.attacker = {x, y, heading};
  w.head_pan = 0.0;
  w.head_tilt = kScanTilt;
  // The ball sits at the attacker's feet, out of the top camera's view at scan tilt.
  w.ball = Eigen::Vector2d(x + 0.15 * std::cos(heading), y + 0.15 * std::sin(heading));
  return w;
}

inline sim::Defender defender_at(double x, double y, double heading = 3.14159265358979323846,
                                 sim::TeamColour band = sim::TeamColour::kBlue) {
  sim::Defender d;
  d.position = Eigen::Vector2d(x, y);
  d.heading = heading;
  d.band = band;
  return d;
}

// Paper Section V, placed by hand from its description (Fig. 6).
// Case 1: two defenders on the centre circle leaving a narrow corridor, the third where
// the opponent penalty mark's x meets the left corner of the penalty box.
inline sim::WorldState paper_case1() {
  sim::WorldState w = world_at(-1.2, 0.0, 0.0);
  w.defenders = {defender_at(0.35, 0.52), defender_at(0.35, -0.52), defender_at(1.2, 1.125)};
  return w;
}
// Case 2: asymmetric, no direct shot.
inline sim::WorldState paper_case2() {
  sim::WorldState w = world_at(-1.2, 0.0, 0.0);
  w.defenders = {defender_at(0.0, 0.0),
                 defender_at(0.8, -0.9, 3.14159265358979323846, sim::TeamColour::kPink),
                 defender_at(1.9, 0.6)};
  return w;
}
// Case 3: symmetric, no direct shot.
inline sim::WorldState paper_case3() {
  sim::WorldState w = world_at(-1.2, 0.0, 0.0);
  w.defenders = {defender_at(0.0, 0.0), defender_at(1.2, 0.7), defender_at(1.2, -0.7)};
  return w;
}

// Fig. 4(b): each scanline drawn in cyan up to its end point, the end point in red.
inline void draw_scan(cv::Mat& image, std::span<const ScanPoint> points) {
  for (const ScanPoint& p : points) {
    const int top = static_cast<int>(p.row);
    cv::line(image, {p.column, image.rows - 1}, {p.column, top}, cv::Scalar(255, 255, 0), 1);
    if (p.end == ScanEnd::kObstacle)
      cv::circle(image, {p.column, top}, 2, cv::Scalar(0, 0, 255), -1);
  }
}

}  // namespace cdemo::vision::test_scenes
