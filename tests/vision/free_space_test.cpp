#include "cdemo/core/free_space.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "cdemo/vision/free_space_detector.hpp"
#include "cdemo/vision/renderer.hpp"
#include "scenes.hpp"
#include "support/test_support.hpp"

namespace cdemo::vision {
namespace {

using test_scenes::kDeg;
constexpr double kInf = std::numeric_limits<double>::infinity();

// --- A geometric expectation, independent of the image pipeline -------------------------
// The world's obstacles as seen from above: the defenders' feet (RendererConfig's leg box),
// the goal posts and nets, and the edge of the carpet. The nearest hit along each bearing
// is where free space should end.
struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

std::vector<Segment> obstacle_outlines(const sim::WorldState& world) {
  const RendererConfig rc;
  std::vector<Segment> out;
  auto add_box = [&out](const Eigen::Vector2d& c, double heading, double hx, double hy) {
    const Eigen::Vector2d f(std::cos(heading), std::sin(heading));
    const Eigen::Vector2d l(-f.y(), f.x());
    const Eigen::Vector2d p[4] = {c + hx * f + hy * l, c - hx * f + hy * l, c - hx * f - hy * l,
                                  c + hx * f - hy * l};
    for (int i = 0; i < 4; ++i) out.push_back({p[i], p[(i + 1) % 4]});
  };
  for (const auto& d : world.defenders) {
    add_box(d.position, d.heading, rc.leg_depth_m / 2.0, world.body.body_width / 2.0);
  }
  const auto& f = world.field;
  for (double side : {-1.0, 1.0}) {
    const double line = side * f.half_length();
    const double back = side * (f.half_length() + f.goal_depth);
    const double half = f.goal_width / 2.0;
    for (double s : {-1.0, 1.0}) {
      add_box({line, s * half}, 0.0, f.goal_post_radius, f.goal_post_radius);
      out.push_back({{line, s * half}, {back, s * half}});
    }
    out.push_back({{back, -half}, {back, half}});
  }
  const double cx = f.half_length() + f.carpet_border;
  const double cy = f.half_width() + f.carpet_border;
  add_box({0.0, 0.0}, 0.0, cx, cy);
  return out;
}

double ray_distance(const Eigen::Vector2d& origin, double bearing,
                    const std::vector<Segment>& outlines) {
  const Eigen::Vector2d d(std::cos(bearing), std::sin(bearing));
  double best = kInf;
  for (const Segment& s : outlines) {
    const Eigen::Vector2d e = s.b - s.a;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - origin;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

// Expected slot distances: the nearest hit over each slot's sector, capped at max range.
std::vector<double> expected_slots(const sim::WorldState& world, const core::DecisionConfig& dc) {
  const auto outlines = obstacle_outlines(world);
  const core::SlotFan fan(dc.slot_count);
  std::vector<double> out(static_cast<std::size_t>(dc.slot_count), dc.max_range_m);
  for (int i = 0; i < fan.count(); ++i) {
    for (double a = fan.lower_edge(i); a < fan.lower_edge(i) + fan.width(); a += 0.1 * kDeg) {
      const double d =
          ray_distance(world.attacker.position(), world.attacker.heading + a, outlines);
      out[static_cast<std::size_t>(i)] = std::min(out[static_cast<std::size_t>(i)], d);
    }
  }
  return out;
}

// The visual-sonar error grows with the square of the distance: one row of the image
// covers (d^2 + h^2) / (h f) metres on the ground (3 mm at 1 m, 11 mm at 2 m, 45 mm at
// 4 m). These bounds are several rows' worth plus the scan's sampling in bearing.
double tolerance(double distance) { return 0.05 + 0.03 * distance * distance; }

class FreeSpaceTest : public ::testing::Test {
 protected:
  // Renders the 5-pan scan of `world` and merges it into slots.
  std::vector<float> scan(sim::WorldState world, const RendererConfig& rc = {}) {
    Renderer renderer(camera_, rc);
    FreeSpaceAccumulator acc(camera_, decision_);
    acc.begin();
    for (double pan : kScanPans) {
      world.head_pan = pan;
      renderer.render(world, image_);
      acc.add_frame(image_, camera_.pose_in_robot_frame(pan, world.head_tilt));
    }
    for (int i = 0; i < decision_.slot_count; ++i) EXPECT_TRUE(acc.covered(i)) << "slot " << i;
    return acc.finish();
  }

  void expect_matches_geometry(const sim::WorldState& world, const std::vector<float>& slots,
                               const char* what) {
    const auto expected = expected_slots(world, decision_);
    ASSERT_EQ(slots.size(), expected.size());
    for (std::size_t i = 0; i < slots.size(); ++i) {
      EXPECT_NEAR(slots[i], expected[i], tolerance(expected[i]))
          << what << ": slot " << i << " measured " << slots[i] << " expected " << expected[i];
    }
  }

  CameraModel camera_;
  core::DecisionConfig decision_;
  cv::Mat image_;
};

TEST_F(FreeSpaceTest, RejectsBadImagesAndConfig) {
  FreeSpaceDetector detector(camera_);
  const CameraPose pose = camera_.pose_in_robot_frame(0.0, kScanTilt);
  EXPECT_THROW(detector.detect(cv::Mat(), pose), std::invalid_argument);
  EXPECT_THROW(detector.detect(cv::Mat(480, 640, CV_8UC1), pose), std::invalid_argument);
  EXPECT_THROW(detector.detect(cv::Mat(240, 320, CV_8UC3), pose), std::invalid_argument);
  FreeSpaceConfig config;
  config.row_step = 0;
  try {
    const FreeSpaceDetector bad(camera_, config);
    FAIL() << "accepted row_step 0";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "row_step");
  }
}

TEST_F(FreeSpaceTest, ScansEveryFifthColumnAndClassifiesThePalette) {
  const FreeSpaceDetector detector(camera_);
  EXPECT_EQ(detector.scanline_count(), 128);
  const Palette p;
  EXPECT_EQ(detector.classify(p.carpet), PixelClass::kGreen);
  EXPECT_EQ(detector.classify(p.line), PixelClass::kWhite);
  EXPECT_EQ(detector.classify(p.robot_white), PixelClass::kWhite);
  EXPECT_EQ(detector.classify(p.ball), PixelClass::kGreen);  // the ball does not block
  for (const Bgr& c : {p.floor, p.wall, p.yellow_goal, p.sky_blue_goal, p.net, p.robot_grey,
                       p.pink_band, p.blue_band}) {
    EXPECT_EQ(detector.classify(c), PixelClass::kOther)
        << int(c.b) << "," << int(c.g) << "," << int(c.r);
  }
  FreeSpaceConfig config;
  config.ball_is_obstacle = true;
  EXPECT_EQ(FreeSpaceDetector(camera_, config).classify(p.ball), PixelClass::kOther);
}

TEST_F(FreeSpaceTest, EmptyFieldReachesTheCarpetEdgeOrMaxRange) {
  const sim::WorldState world = test_scenes::world_at(-1.5, 0.0, 0.0);
  const auto slots = scan(world);
  expect_matches_geometry(world, slots, "empty field");
  // Side slots end at the carpet edge 2.7 m away; ahead is clear to max range.
  EXPECT_NEAR(slots.front(), 2.7, 0.2);
  EXPECT_NEAR(slots.back(), 2.7, 0.2);
  EXPECT_FLOAT_EQ(slots[7], 4.0F);
}

TEST_F(FreeSpaceTest, FieldLinesAreNotObstacles) {
  // Looking along the field from just behind the centre circle: the centre line, the circle,
  // the penalty mark and the penalty box are all in view, and none of them ends free space.
  sim::WorldState world = test_scenes::world_at(-1.0, 0.0, 0.0);
  FreeSpaceDetector detector(camera_);
  Renderer renderer(camera_);
  renderer.render(world, image_);
  const auto points = detector.detect(image_, camera_.pose_in_robot_frame(0.0, kScanTilt));
  int beyond = 0;
  for (const ScanPoint& p : points) {
    // Whatever a scanline hits first must be the goal, or the carpet edge, at 3.9 m or more.
    EXPECT_NE(p.end, ScanEnd::kNoGreen);
    if (p.end == ScanEnd::kFreeToTop || p.distance > 3.9) ++beyond;
  }
  EXPECT_EQ(beyond, static_cast<int>(points.size()));
  const auto slots = scan(world);
  expect_matches_geometry(world, slots, "lines");
}

TEST_F(FreeSpaceTest, DefenderStraightAheadAtOneAndTwoMetres) {
  const RendererConfig rc;
  for (double range : {1.0, 2.0}) {
    sim::WorldState world = test_scenes::world_at(-1.5, 0.0, 0.0);
    world.defenders = {test_scenes::defender_at(-1.5 + range, 0.0)};
    const auto slots = scan(world);
    const double front = range - rc.leg_depth_m / 2.0;
    const double error = slots[7] - front;
    RecordProperty(range == 1.0 ? "error_at_1m_mm" : "error_at_2m_mm",
                   static_cast<int>(std::lround(error * 1000.0)));
    // Stated tolerance: 10 cm at 1 m, 20 cm at 2 m (measured: a few centimetres).
    EXPECT_NEAR(slots[7], front, range == 1.0 ? 0.10 : 0.20) << "defender at " << range << " m";
    expect_matches_geometry(world, slots, range == 1.0 ? "defender at 1 m" : "defender at 2 m");
  }
}

TEST_F(FreeSpaceTest, DefenderToTheLeftBlocksOnlyItsSlot) {
  const double bearing = 36.0 * kDeg;  // the middle of slot 10
  sim::WorldState world = test_scenes::world_at(-1.5, 0.0, 0.0);
  const Eigen::Vector2d at =
      Eigen::Vector2d(-1.5, 0.0) + 1.5 * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
  world.defenders = {test_scenes::defender_at(at.x(), at.y(), bearing + 3.14159265358979323846)};
  const auto slots = scan(world);
  EXPECT_NEAR(slots[10], 1.5 - 0.08, 0.12);
  EXPECT_GT(slots[7], 3.9F);
  EXPECT_GT(slots[4], 2.5F);
  expect_matches_geometry(world, slots, "defender left");
}

TEST_F(FreeSpaceTest, PaperCasesMatchTheGeometry) {
  expect_matches_geometry(test_scenes::paper_case1(), scan(test_scenes::paper_case1()), "case 1");
  expect_matches_geometry(test_scenes::paper_case2(), scan(test_scenes::paper_case2()), "case 2");
  expect_matches_geometry(test_scenes::paper_case3(), scan(test_scenes::paper_case3()), "case 3");
}

TEST_F(FreeSpaceTest, LooksIntoTheGoal) {
  // From the penalty mark: the posts end free space at ~2.1 m, the back net at ~2.5 m.
  const sim::WorldState world = test_scenes::world_at(1.0, 0.0, 0.0);
  const auto slots = scan(world);
  expect_matches_geometry(world, slots, "goal");
  EXPECT_NEAR(slots[7], 2.5, tolerance(2.5));
}

TEST_F(FreeSpaceTest, SurvivesNoiseAndDimmerLight) {
  RendererConfig rc;
  rc.noise_sigma = 6.0;
  rc.brightness = 0.85;
  rc.brightness_jitter = 0.1;
  rc.seed = 7;
  sim::WorldState world = test_scenes::paper_case1();
  expect_matches_geometry(world, scan(world, rc), "case 1, noisy");
}

TEST_F(FreeSpaceTest, ScanlineWithoutGreenIsFullyOccupied) {
  sim::WorldState world = test_scenes::world_at(-1.5, 0.0, 0.0);
  world.defenders = {test_scenes::defender_at(-1.05, 0.0)};  // 0.45 m: fills the view's bottom
  Renderer renderer(camera_);
  renderer.render(world, image_);
  FreeSpaceDetector detector(camera_);
  const auto points = detector.detect(image_, camera_.pose_in_robot_frame(0.0, kScanTilt));
  const ScanPoint& middle = points[points.size() / 2];
  EXPECT_EQ(middle.end, ScanEnd::kNoGreen);
  EXPECT_EQ(middle.distance, 0.0);
  EXPECT_NEAR(middle.bearing, 0.0, 1.0 * kDeg);
  EXPECT_EQ(points.front().end, ScanEnd::kObstacle);  // the carpet edge far to the right
  FreeSpaceAccumulator acc(camera_, decision_);
  acc.begin();
  acc.add_points(points);
  EXPECT_EQ(acc.finish()[7], 0.0F);
}

// Issue 16: over carpet the scan reads every other sample (skip_isolated_samples). Its
// output must be the reference's, point for point, bit for bit: on rendered scenes with
// noise and dim light, and on carpet sprinkled with one- and two-sample runs of white
// and of other colours, where a wrong skip would show first.
void expect_same_points(std::span<const ScanPoint> fast, std::span<const ScanPoint> reference,
                        const std::string& what) {
  ASSERT_EQ(fast.size(), reference.size());
  for (std::size_t i = 0; i < fast.size(); ++i) {
    EXPECT_EQ(fast[i].column, reference[i].column) << what << " point " << i;
    EXPECT_EQ(fast[i].row, reference[i].row) << what << " point " << i;
    EXPECT_EQ(fast[i].end, reference[i].end) << what << " point " << i;
    EXPECT_EQ(fast[i].bearing, reference[i].bearing) << what << " point " << i;
    EXPECT_EQ(fast[i].distance, reference[i].distance) << what << " point " << i;
  }
}

TEST_F(FreeSpaceTest, SkippingIsolatedSamplesGivesTheReferenceOutput) {
  for (const int min_samples : {2, 3}) {
    for (const bool ball_is_obstacle : {false, true}) {
      FreeSpaceConfig config;
      config.min_obstacle_samples = min_samples;
      config.ball_is_obstacle = ball_is_obstacle;
      FreeSpaceConfig reference_config = config;
      reference_config.skip_isolated_samples = false;
      FreeSpaceDetector fast(camera_, config);
      FreeSpaceDetector reference(camera_, reference_config);
      const std::string what =
          "min " + std::to_string(min_samples) + (ball_is_obstacle ? " ball" : "");
      // Rendered scenes: the paper's cases and a few more, clean and noisy, five pans.
      std::vector<sim::WorldState> worlds = {test_scenes::paper_case1(), test_scenes::paper_case2(),
                                             test_scenes::paper_case3()};
      sim::WorldState near = test_scenes::world_at(-1.5, 0.0, 0.0);
      near.defenders = {test_scenes::defender_at(-1.05, 0.0)};
      worlds.push_back(near);
      worlds.push_back(test_scenes::world_at(2.0, 1.0, 0.6));
      int seed = 0;
      for (auto world : worlds) {
        for (const double sigma : {0.0, 6.0, 25.0}) {
          RendererConfig rc;
          rc.noise_sigma = sigma;
          rc.brightness = sigma > 20.0 ? 0.8 : 1.0;
          rc.seed = static_cast<std::uint64_t>(++seed);
          Renderer renderer(camera_, rc);
          for (const double pan : kScanPans) {
            world.head_pan = pan;
            renderer.render(world, image_);
            const auto pose = camera_.pose_in_robot_frame(pan, world.head_tilt);
            const auto points = reference.detect(image_, pose);
            const std::vector<ScanPoint> expected(points.begin(), points.end());
            expect_same_points(fast.detect(image_, pose), expected, what + " rendered");
          }
        }
      }
      // Carpet with runs of 1 to 3 samples of white or another colour, at densities from
      // sparse to so dense that runs touch.
      std::mt19937 random(11);
      const auto pose = camera_.pose_in_robot_frame(0.0, kScanTilt);
      for (const double density : {0.002, 0.02, 0.1, 0.3}) {
        image_.create(camera_.height(), camera_.width(), CV_8UC3);
        image_.setTo(cv::Scalar(40, 150, 50));  // carpet
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        for (int v = 0; v < image_.rows; ++v) {
          for (int u = 0; u < image_.cols; ++u) {
            if (unit(random) >= density) continue;
            const bool white = unit(random) < 0.5;
            const int length = 1 + static_cast<int>(unit(random) * 6.0);  // 1-3 samples
            for (int d = 0; d < length && v + d < image_.rows; ++d) {
              image_.at<cv::Vec3b>(v + d, u) =
                  white ? cv::Vec3b(230, 230, 230) : cv::Vec3b(90, 60, 200);
            }
          }
        }
        const auto points = reference.detect(image_, pose);
        const std::vector<ScanPoint> expected(points.begin(), points.end());
        expect_same_points(fast.detect(image_, pose), expected,
                           what + " sprinkled " + std::to_string(density));
      }
    }
  }
}

TEST_F(FreeSpaceTest, DetectionDoesNotAllocatePerFrame) {
  Renderer renderer(camera_);
  renderer.render(test_scenes::paper_case3(), image_);
  FreeSpaceAccumulator acc(camera_, decision_);
  const CameraPose pose = camera_.pose_in_robot_frame(0.0, kScanTilt);
  acc.begin();
  (void)acc.add_frame(image_, pose);  // warm up
  std::vector<float> slots;
  acc.finish(slots);
  test_alloc::CountAllocations count;
  acc.begin();
  for (int i = 0; i < 5; ++i) (void)acc.add_frame(image_, pose);
  acc.finish(slots);
  EXPECT_EQ(count.count(), 0U);
}

TEST_F(FreeSpaceTest, UncoveredSlotsFollowTheDocumentedChoice) {
  auto point = [](double bearing, double distance) {
    ScanPoint p;
    p.end = ScanEnd::kObstacle;
    p.bearing = bearing;
    p.distance = distance;
    return p;
  };
  // Only slots 3 (1.0 m), 7 (2.0 m, twice) and 8 (5 m: beyond max range) are seen.
  const std::vector<ScanPoint> points = {point(-45.0 * kDeg, 1.0), point(1.0 * kDeg, 2.5),
                                         point(-1.0 * kDeg, 2.0), point(10.0 * kDeg, 5.0),
                                         point(100.0 * kDeg, 0.1)};
  FreeSpaceAccumulator nearest(camera_, decision_);
  nearest.begin();
  nearest.add_points(points);
  const auto a = nearest.finish();
  EXPECT_FLOAT_EQ(a[3], 1.0F);
  EXPECT_FLOAT_EQ(a[7], 2.0F);
  EXPECT_FLOAT_EQ(a[8], 4.0F);  // capped
  EXPECT_FLOAT_EQ(a[0], 1.0F);  // nearest covered is slot 3
  EXPECT_FLOAT_EQ(a[5], 1.0F);  // slots 3 and 7 tie at distance 2: the smaller wins
  EXPECT_FLOAT_EQ(a[6], 2.0F);
  EXPECT_FLOAT_EQ(a[14], 4.0F);
  EXPECT_FALSE(nearest.covered(0));
  EXPECT_TRUE(nearest.covered(3));
  FreeSpaceAccumulator optimistic(camera_, decision_, {}, UncoveredSlots::kMaxRange);
  optimistic.begin();
  optimistic.add_points(points);
  const auto b = optimistic.finish();
  EXPECT_FLOAT_EQ(b[0], 4.0F);
  EXPECT_FLOAT_EQ(b[3], 1.0F);
  // No frame at all: everything at max range.
  optimistic.begin();
  const auto c = optimistic.finish();
  EXPECT_TRUE(std::all_of(c.begin(), c.end(), [](float d) { return d == 4.0F; }));
}

// Fig. 4(b) of the paper: the scanlines and their end points over a rendered frame. Written
// into the test's temporary folder; with CDEMO_WRITE_DOC_IMAGES=1 also to docs/img/.
TEST_F(FreeSpaceTest, SavesAnAnnotatedCameraView) {
  sim::WorldState world = test_scenes::paper_case1();
  world.head_pan = 0.0;
  Renderer renderer(camera_);
  renderer.render(world, image_);
  FreeSpaceDetector detector(camera_);
  const auto points = detector.detect(image_, camera_.pose_in_robot_frame(0.0, kScanTilt));
  cv::Mat annotated = image_.clone();
  test_scenes::draw_scan(annotated, points);
  const test::TempDir dir;
  const std::string path = dir.file("camera_view.png");
  ASSERT_TRUE(cv::imwrite(path, annotated));
  const cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_EQ(back.size(), annotated.size());
  EXPECT_EQ(cv::norm(back, annotated, cv::NORM_INF), 0.0);
  const char* write_docs = std::getenv("CDEMO_WRITE_DOC_IMAGES");
  if (write_docs != nullptr && std::string(write_docs) == "1") {
    const std::filesystem::path docs = test::source_path("docs/img");
    std::filesystem::create_directories(docs);
    EXPECT_TRUE(cv::imwrite((docs / "camera_view.png").string(), annotated));
    EXPECT_TRUE(cv::imwrite((docs / "camera_view_raw.png").string(), image_));
  }
}

}  // namespace
}  // namespace cdemo::vision
