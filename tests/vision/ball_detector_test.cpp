#include "cdemo/vision/ball_detector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/vision/renderer.hpp"
#include "scenes.hpp"

namespace cdemo::vision {
namespace {

using test_scenes::defender_at;
using test_scenes::kDeg;

constexpr double kSearchTilt = 0.35;  // the FSM's search and look tilt

struct Cameras {
  CameraModel top{nao_top_camera()};
  CameraModel bottom{nao_bottom_camera()};
};

// A field with the robot at `robot` and the ball at `ball` (field frame), head at
// (pan, tilt); nothing else unless the caller adds it.
sim::WorldState scene(const geometry::Pose2& robot, const Eigen::Vector2d& ball, double pan,
                      double tilt = kSearchTilt) {
  sim::WorldState w;
  w.attacker = robot;
  w.head_pan = pan;
  w.head_tilt = tilt;
  w.ball = ball;
  return w;
}

// Renders the world through one camera and runs the detector with the robot-frame
// camera pose, as the robot does.
std::optional<BallPercept> detect(const CameraModel& camera, const sim::WorldState& world,
                                  RendererConfig config = {}) {
  Renderer renderer(camera, config);
  BallDetector detector(camera);
  cv::Mat image;
  renderer.render(world, image);
  return detector.detect(image, camera.pose_in_robot_frame(world.head_pan, world.head_tilt));
}

geometry::Vec2 truth_in_robot_frame(const sim::WorldState& w) {
  return geometry::to_local(w.attacker, w.ball);
}

// --- Detection and accuracy over distance and head pan --------------------------------

struct Cell {
  int trials = 0;
  int detected = 0;
  std::vector<double> errors;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(v.size() - 1, p * (v.size() - 1) + 0.5));
  return v[i];
}

TEST(BallDetector, DetectsOverDistancesAndPansWithBoundedError) {
  const Cameras cams;
  RendererConfig noisy;
  noisy.noise_sigma = 6.0;
  noisy.brightness_jitter = 0.1;
  Renderer top(cams.top, noisy);
  noisy.seed = 2;
  Renderer bottom(cams.bottom, noisy);
  BallDetector top_detector(cams.top);
  BallDetector bottom_detector(cams.bottom);
  const std::vector<double> distances = {0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0};
  const std::vector<double> pans = {0.0, 0.75, 1.5};
  const std::vector<double> offsets = {-0.3, 0.0, 0.3};  // ball bearing minus head pan
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  std::vector<std::vector<Cell>> cells(pans.size(), std::vector<Cell>(distances.size()));
  cv::Mat image;
  for (std::size_t p = 0; p < pans.size(); ++p) {
    for (std::size_t k = 0; k < distances.size(); ++k) {
      for (double offset : offsets) {
        for (int i = 0; i < 12; ++i) {
          const double d = distances[k] * (1.0 + 0.03 * jitter(rng));
          const double bearing = pans[p] + offset + 0.02 * jitter(rng);
          // The robot turned so that the ball lies along the field's x axis, on carpet.
          const geometry::Pose2 robot{-2.3, 0.0, -pans[p] - offset};
          const Eigen::Vector2d ball =
              geometry::to_parent(robot, d * geometry::unit_vector(bearing));
          const auto world = scene(robot, ball, pans[p]);
          std::optional<BallPercept> best;
          for (int c = 0; c < 2; ++c) {
            const CameraModel& model = c == 0 ? cams.top : cams.bottom;
            (c == 0 ? top : bottom).render(world, image);
            auto percept = (c == 0 ? top_detector : bottom_detector)
                               .detect(image, model.pose_in_robot_frame(pans[p], kSearchTilt));
            if (percept && (!best || percept->pixels > best->pixels)) best = percept;
          }
          Cell& cell = cells[p][k];
          ++cell.trials;
          if (!best) continue;
          ++cell.detected;
          cell.errors.push_back((best->position - truth_in_robot_frame(world)).norm());
        }
      }
    }
  }
  const bool print = std::getenv("CDEMO_BALL_TABLE") != nullptr;
  if (print) std::printf("| distance | pan | detected | median error | 95th pct error |\n");
  for (std::size_t p = 0; p < pans.size(); ++p) {
    for (std::size_t k = 0; k < distances.size(); ++k) {
      const Cell& cell = cells[p][k];
      const double rate = static_cast<double>(cell.detected) / cell.trials;
      const double median = percentile(cell.errors, 0.5);
      const double p95 = percentile(cell.errors, 0.95);
      if (print) {
        std::printf("| %.2f m | %.0f deg | %.0f %% | %.1f cm | %.1f cm |\n", distances[k],
                    pans[p] / kDeg, 100.0 * rate, 100.0 * median, 100.0 * p95);
      }
      const double d = distances[k];
      // Every ball up to 4 m is found; at 5 m (8 px across) most are.
      EXPECT_GE(rate, d <= 4.0 ? 0.97 : 0.8) << "d = " << d << ", pan = " << pans[p];
      // One row of the image covers (d^2 + h^2) / (h f) of ground: 7 cm per pixel at 5 m.
      EXPECT_LE(median, 0.005 + 0.001 * d * d) << "d = " << d << ", pan = " << pans[p];
      EXPECT_LE(p95, 0.01 + 0.002 * d * d) << "d = " << d << ", pan = " << pans[p];
    }
  }
}

TEST(BallDetector, ProjectsTheBallCentreAccurately) {
  const Cameras cams;
  struct Case {
    const CameraModel* camera;
    double distance;
    double bearing;
    double pan;
    double tolerance_m;
  };
  const Case cases[] = {
      {&cams.bottom, 0.2, 0.0, 0.0, 0.004}, {&cams.bottom, 0.3, 0.2, 0.0, 0.005},
      {&cams.top, 1.0, 0.0, 0.0, 0.01},     {&cams.top, 1.0, 0.3, 0.0, 0.01},
      {&cams.top, 2.0, -0.2, -0.3, 0.02},   {&cams.top, 3.0, 0.4, 0.4, 0.04},
  };
  for (const Case& c : cases) {
    const geometry::Pose2 robot{-1.0, 0.2, 0.1};
    const Eigen::Vector2d ball =
        geometry::to_parent(robot, c.distance * geometry::unit_vector(c.bearing));
    const auto world = scene(robot, ball, c.pan);
    const auto percept = detect(*c.camera, world);
    ASSERT_TRUE(percept.has_value()) << "d = " << c.distance << ", bearing = " << c.bearing;
    const geometry::Vec2 truth = truth_in_robot_frame(world);
    EXPECT_LT((percept->position - truth).norm(), c.tolerance_m)
        << "d = " << c.distance << ", bearing = " << c.bearing << ": got (" << percept->position.x()
        << ", " << percept->position.y() << ")";
    EXPECT_FALSE(percept->clipped);
    EXPECT_NEAR(percept->radius_px, percept->expected_radius_px,
                0.15 * percept->expected_radius_px + 1.0);
    // The stated uncertainty covers the error (3 sigma along the widest axis).
    EXPECT_LT((percept->position - truth).norm(),
              3.0 * std::sqrt(percept->covariance.eigenvalues().real().maxCoeff()) + 0.002);
  }
}

TEST(BallDetector, SeesNoBallWhenThereIsNone) {
  const Cameras cams;
  // The ball behind the robot; in view: two defenders with pink and blue bands, the
  // yellow goal and the field lines.
  const geometry::Pose2 robot{0.5, 0.0, 0.0};
  auto world = scene(robot, Eigen::Vector2d(-1.0, 0.0), 0.0, 0.1);
  world.defenders = {defender_at(1.5, 0.3, 3.1, sim::TeamColour::kPink),
                     defender_at(1.8, -0.4, 3.1, sim::TeamColour::kBlue)};
  for (const CameraModel* camera : {&cams.top, &cams.bottom}) {
    for (double pan : {-1.0, 0.0, 1.0}) {
      world.head_pan = pan;
      RendererConfig noisy;
      noisy.noise_sigma = 6.0;
      EXPECT_FALSE(detect(*camera, world, noisy).has_value()) << "pan " << pan;
    }
  }
}

TEST(BallDetector, FindsABallPartlyOutOfTheFrame) {
  const Cameras cams;
  const geometry::Pose2 robot{-1.0, 0.0, 0.0};
  // At 1 m the ball is 40 px across; the image's left edge lies at 23.9 degrees.
  for (double bearing_deg : {24.0, 24.8}) {
    const Eigen::Vector2d ball =
        geometry::to_parent(robot, 1.0 * geometry::unit_vector(bearing_deg * kDeg));
    const auto world = scene(robot, ball, 0.0);
    const auto percept = detect(cams.top, world);
    ASSERT_TRUE(percept.has_value()) << bearing_deg;
    EXPECT_TRUE(percept->clipped) << bearing_deg;
    EXPECT_LT((percept->position - truth_in_robot_frame(world)).norm(), 0.03) << bearing_deg;
  }
}

// The band between the two cameras' images (issue 24). At the search tilt 0.35 the bottom
// image ends 0.55 m ahead and the top one starts 0.61 m ahead, and a ball 0.57-0.60 m away
// lies wholly between them: no pixel of it in either image, whatever the detector. The
// FSM's search therefore reads a second tilt at each head stop (BallSearchConfig::tilts,
// 0.35 and 0.15). Here, at every distance of the band in 1 cm steps, ahead and panned:
//  - an image that holds a visible part of the ball (a cap cut by the image edge, at least
//    kCutPixels orange pixels) gives a percept within 4 cm of the truth;
//  - at the two search tilts together the ball is found at every distance.
TEST(BallDetector, FindsABallCutByTheImageEdgeAndNoneIsLostBetweenTheSearchTilts) {
  const Cameras cams;
  constexpr std::array<double, 2> kSearchTilts = {0.35, 0.15};
  constexpr int kCutPixels = 40;
  int missed = 0;
  int cut_percepts = 0;
  std::string where;
  for (double pan : {0.0, 0.7}) {
    for (int cm = 45; cm <= 85; ++cm) {
      const double d = cm / 100.0;
      bool found = false;
      for (double tilt : kSearchTilts) {
        const auto w = scene({0.0, 0.0, 0.0}, d * geometry::unit_vector(pan), pan, tilt);
        for (const CameraModel* camera : {&cams.bottom, &cams.top}) {
          Renderer renderer(*camera);
          BallDetector detector(*camera);
          cv::Mat image;
          renderer.render(w, image);
          int orange = 0;
          for (int v = 0; v < image.rows; ++v) {
            for (int u = 0; u < image.cols; ++u) {
              const auto& p = image.at<cv::Vec3b>(v, u);
              orange += detector.is_orange({p[0], p[1], p[2]}) ? 1 : 0;
            }
          }
          const auto percept = detector.detect(image, camera->pose_in_robot_frame(pan, tilt));
          if (percept) {
            found = true;
            if (percept->clipped) ++cut_percepts;
            EXPECT_LT((percept->position - truth_in_robot_frame(w)).norm(), 0.04)
                << "ball at " << d << " m, pan " << pan << ", tilt " << tilt;
          } else {
            EXPECT_LT(orange, kCutPixels)
                << "a ball cut by the image edge (" << orange << " px) not found at " << d
                << " m, pan " << pan << ", tilt " << tilt;
          }
        }
      }
      if (!found) {
        ++missed;
        where += " " + std::to_string(cm) + " cm (pan " + std::to_string(pan) + ")";
      }
    }
  }
  EXPECT_EQ(missed, 0) << "not found at either search tilt at" << where;
  EXPECT_GT(cut_percepts, 4);  // the band does hold cut balls, and they were found
}

TEST(BallDetector, FindsABallPartlyBehindADefenderAndNotOneFullyBehind) {
  const Cameras cams;
  const geometry::Pose2 robot{-1.0, 0.0, 0.0};
  // A defender 1.2 m ahead; seen from the robot its legs (0.28 m wide) hide the ball
  // 0.4 m behind it up to about y = 0.2.
  const Eigen::Vector2d partly(0.6, 0.2);
  auto world = scene(robot, partly, 0.0);
  world.defenders = {defender_at(0.2, 0.0)};
  auto percept = detect(cams.top, world);
  ASSERT_TRUE(percept.has_value());
  EXPECT_TRUE(percept->clipped);
  EXPECT_LT((percept->position - truth_in_robot_frame(world)).norm(), 0.06);

  world.ball = Eigen::Vector2d(0.6, 0.0);  // hidden
  EXPECT_FALSE(detect(cams.top, world).has_value());
}

TEST(BallDetector, RejectsABlobOfTheWrongSize) {
  const Cameras cams;
  const CameraModel& camera = cams.top;
  // A plain carpet image with an orange disc ten times too small for where it lies.
  cv::Mat image(camera.height(), camera.width(), CV_8UC3, cv::Scalar(50, 150, 45));
  const auto pose = camera.pose_in_robot_frame(0.0, kSearchTilt);
  const auto pixel = camera.project(pose, Eigen::Vector3d(1.0, 0.0, geometry::kBallRadius));
  ASSERT_TRUE(pixel.has_value());
  auto disc = [&](double radius) {
    image.setTo(cv::Scalar(50, 150, 45));
    for (int v = 0; v < image.rows; ++v)
      for (int u = 0; u < image.cols; ++u)
        if (std::hypot(u + 0.5 - pixel->x(), v + 0.5 - pixel->y()) < radius)
          image.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 110, 250);
  };
  BallDetector detector(camera);
  const double expected = camera.fx() * geometry::kBallRadius / 1.0;
  disc(expected);
  EXPECT_TRUE(detector.detect(image, pose).has_value());
  disc(expected * 3.0);
  EXPECT_FALSE(detector.detect(image, pose).has_value());
  disc(expected * 0.3);
  EXPECT_FALSE(detector.detect(image, pose).has_value());
}

TEST(BallDetector, ClassifiesOrangeAgainstThePalette) {
  const BallDetector detector{CameraModel{}};
  const Palette palette;
  EXPECT_TRUE(detector.is_orange(palette.ball));
  for (const Bgr& c : {palette.carpet, palette.line, palette.floor, palette.wall,
                       palette.yellow_goal, palette.sky_blue_goal, palette.net, palette.robot_white,
                       palette.robot_grey, palette.pink_band, palette.blue_band}) {
    EXPECT_FALSE(detector.is_orange(c)) << int(c.b) << "," << int(c.g) << "," << int(c.r);
  }
}

TEST(BallDetector, RejectsBadConfigAndImages) {
  BallDetectorConfig c;
  c.column_step = 0;
  EXPECT_THROW(c.validate(), core::ConfigError);
  c = {};
  c.radius_tolerance = -1.0;
  EXPECT_THROW(c.validate(), core::ConfigError);
  BallDetector detector{CameraModel{}};
  const cv::Mat small(10, 10, CV_8UC3);
  EXPECT_THROW((void)detector.detect(small, CameraModel{}.pose_in_robot_frame(0.0, 0.3)),
               std::invalid_argument);
}

// --- The renderer draws the ball as the camera would see a sphere ---------------------

TEST(Renderer, DrawsTheBallAsThePerspectiveOutlineOfASphere) {
  const CameraModel camera;
  Renderer renderer(camera);
  const geometry::Pose2 robot{-1.0, 0.0, 0.0};
  // Near the image corner, where a sphere's outline is stretched most.
  const Eigen::Vector2d ball = geometry::to_parent(robot, 0.9 * geometry::unit_vector(20.0 * kDeg));
  const auto world = scene(robot, ball, 0.0, 0.25);
  cv::Mat image;
  renderer.render(world, image);
  const auto pose = camera.pose(robot, 0.0, 0.25);
  const Eigen::Vector3d centre(ball.x(), ball.y(), geometry::kBallRadius);
  const Bgr orange = renderer.config().palette.ball;
  int inside = 0;
  int mismatched = 0;
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      // Distance from the ball's centre to the pixel's ray, against the radius.
      const Eigen::Vector3d ray = camera.pixel_ray(pose, u + 0.5, v + 0.5);
      const Eigen::Vector3d to_centre = centre - pose.position;
      const double miss = (to_centre - ray * to_centre.dot(ray)).norm();
      const double px = miss / to_centre.norm() * camera.fx() -
                        geometry::kBallRadius / to_centre.norm() * camera.fx();
      const auto& p = image.at<cv::Vec3b>(v, u);
      const bool is_ball = p[0] == orange.b && p[1] == orange.g && p[2] == orange.r;
      if (px < -0.7) {
        ++inside;
        if (!is_ball) ++mismatched;
      } else if (px > 0.7 && is_ball) {
        ++mismatched;
      }
    }
  }
  EXPECT_GT(inside, 800);
  EXPECT_EQ(mismatched, 0);
}

}  // namespace
}  // namespace cdemo::vision
