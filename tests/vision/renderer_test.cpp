#include "cdemo/vision/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "cdemo/core/decision_config.hpp"
#include "scenes.hpp"

namespace cdemo::vision {
namespace {

using test_scenes::kDeg;

Bgr pixel_at(const cv::Mat& image, const Eigen::Vector2d& pixel) {
  const auto& p = image.at<cv::Vec3b>(static_cast<int>(pixel.y()), static_cast<int>(pixel.x()));
  return {p[0], p[1], p[2]};
}

void expect_colour(const Bgr& actual, const Bgr& expected, int tolerance, const char* what) {
  EXPECT_NEAR(actual.b, expected.b, tolerance) << what;
  EXPECT_NEAR(actual.g, expected.g, tolerance) << what;
  EXPECT_NEAR(actual.r, expected.r, tolerance) << what;
}

class RendererTest : public ::testing::Test {
 protected:
  CameraModel camera_;
  Palette palette_;
};

TEST_F(RendererTest, RejectsInvalidConfigNamingTheKey) {
  RendererConfig config;
  config.noise_sigma = -1.0;
  try {
    const Renderer renderer(camera_, config);
    FAIL() << "accepted a negative noise sigma";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "noise_sigma");
  }
  config = {};
  config.texture_resolution_m = 0.0;
  EXPECT_THROW(Renderer(camera_, config), core::ConfigError);
}

TEST_F(RendererTest, ReusesTheOutputBufferAndDoesNotAllocatePerFrame) {
  Renderer renderer(camera_);
  sim::WorldState world = test_scenes::paper_case1();
  cv::Mat out;
  renderer.render(world, out);
  ASSERT_EQ(out.type(), CV_8UC3);
  ASSERT_EQ(out.cols, 640);
  ASSERT_EQ(out.rows, 480);
  const std::uint8_t* buffer = out.data;
  test_alloc::CountAllocations count;
  for (double pan : kScanPans) {
    world.head_pan = pan;
    renderer.render(world, out);
  }
  EXPECT_EQ(count.count(), 0U);
  EXPECT_EQ(out.data, buffer);
}

TEST_F(RendererTest, HorizonRowIsWhereTheCameraModelPutsIt) {
  Renderer renderer(camera_);
  // Facing the side line, so that no goal stands on the horizon.
  sim::WorldState world = test_scenes::world_at(-1.0, 0.0, 90.0 * kDeg);
  world.head_tilt = 10.0 * kDeg;
  cv::Mat out;
  renderer.render(world, out);
  const CameraPose pose = camera_.pose(world.attacker, world.head_pan, world.head_tilt);
  const double horizon = camera_.horizon_row(pose);
  ASSERT_GT(horizon, 20.0);
  for (int u : {5, 320, 630}) {
    // Just above: the wall; just below: the hall floor far beyond the carpet.
    expect_colour(pixel_at(out, {u + 0.5, horizon - 1.5}), palette_.wall, 0, "above horizon");
    expect_colour(pixel_at(out, {u + 0.5, horizon + 1.5}), palette_.floor, 0, "below horizon");
  }
}

TEST_F(RendererTest, GroundShowsCarpetLinesAndFloorWhereTheyAre) {
  Renderer renderer(camera_);
  const sim::WorldState world = test_scenes::world_at(-1.0, 0.0, 0.0);
  const CameraPose pose = camera_.pose(world.attacker, world.head_pan, world.head_tilt);
  cv::Mat out;
  renderer.render(world, pose, out);
  auto at = [&](double x, double y) {
    const auto pixel = camera_.project(pose, {x, y, 0.0});
    EXPECT_TRUE(pixel.has_value()) << x << ", " << y;
    return pixel ? pixel_at(out, *pixel) : Bgr{};
  };
  expect_colour(at(-0.2, 0.3), palette_.carpet, 0, "carpet");
  expect_colour(at(0.0, 0.3), palette_.line, 0, "centre line");
  expect_colour(at(0.625, 0.0), palette_.line, 0, "centre circle");
  expect_colour(at(1.2, 0.0), palette_.line, 0, "penalty mark");
  expect_colour(at(2.35, -0.5), palette_.line, 0, "penalty box front");
  expect_colour(at(1.5, -0.8), palette_.carpet, 0, "carpet");
  expect_colour(at(3.9, 1.5), palette_.floor, 0, "floor beyond the carpet");
  // Nothing of the attacker itself is drawn: the bottom of the image is carpet.
  expect_colour(pixel_at(out, {320.5, 479.5}), palette_.carpet, 0, "no own body");
}

TEST_F(RendererTest, BallIsOrangeWhereItProjects) {
  Renderer renderer(camera_);
  sim::WorldState world = test_scenes::world_at(-1.0, 0.0, 0.0);
  world.ball = Eigen::Vector2d(0.4, -0.2);
  const CameraPose pose = camera_.pose(world.attacker, world.head_pan, world.head_tilt);
  cv::Mat out;
  renderer.render(world, pose, out);
  const auto centre = camera_.project(pose, {0.4, -0.2, sim::kBallRadius});
  ASSERT_TRUE(centre.has_value());
  expect_colour(pixel_at(out, *centre), palette_.ball, 0, "ball centre");
  // About 2 * 722 * 0.028 / 1.45 = 28 pixels across: 10 px to the side is still ball,
  // 20 px is carpet.
  expect_colour(pixel_at(out, *centre + Eigen::Vector2d(10.0, 0.0)), palette_.ball, 0, "ball");
  expect_colour(pixel_at(out, *centre + Eigen::Vector2d(20.0, 0.0)), palette_.carpet, 0, "beside");
}

TEST_F(RendererTest, DefenderBodyBandAndOcclusion) {
  Renderer renderer(camera_);
  sim::WorldState world = test_scenes::world_at(-1.5, 0.0, 0.0);
  world.head_tilt = 5.0 * kDeg;
  // A pink defender 1 m ahead hides the right half of a blue one 2 m ahead.
  world.defenders = {test_scenes::defender_at(0.5, 0.25, 3.14159, sim::TeamColour::kBlue),
                     test_scenes::defender_at(-0.5, 0.0, 3.14159, sim::TeamColour::kPink)};
  const CameraPose pose = camera_.pose(world.attacker, world.head_pan, world.head_tilt);
  cv::Mat out;
  renderer.render(world, pose, out);
  const sim::RobotBody body;
  const double band_z = body.waist_band_z + body.waist_band_height / 2.0;
  // Points on the front faces (the defenders face the attacker, torso 0.2 m deep).
  auto at = [&](double x, double y, double z) {
    const auto pixel = camera_.project(pose, {x, y, z});
    EXPECT_TRUE(pixel.has_value()) << x << ", " << y << ", " << z;
    return pixel ? pixel_at(out, *pixel) : Bgr{};
  };
  expect_colour(at(-0.6, 0.0, band_z), palette_.pink_band, 0, "near band");
  expect_colour(at(-0.6, 0.0, 0.42), palette_.robot_white, 0, "near torso");
  expect_colour(at(-0.58, 0.0, 0.2), palette_.robot_grey, 0, "near legs");
  // The far robot's band shows beside the near one, and is hidden behind its torso.
  expect_colour(at(0.4, 0.35, band_z), palette_.blue_band, 0, "far band beside");
  expect_colour(at(0.4, 0.2, band_z), palette_.robot_white, 0, "far band behind the torso");
}

TEST_F(RendererTest, GoalsAreColouredBySide) {
  Renderer renderer(camera_);
  sim::WorldState world = test_scenes::world_at(1.0, 0.0, 0.0);
  world.head_tilt = 0.0;
  const CameraPose pose = camera_.pose(world.attacker, 0.0, 0.0);
  cv::Mat out;
  renderer.render(world, pose, out);
  const auto post = camera_.project(pose, {2.96, 0.7, 0.4});
  ASSERT_TRUE(post.has_value());
  expect_colour(pixel_at(out, *post), palette_.yellow_goal, 0, "opponent post");
  const auto back = camera_.project(pose, {3.5, 0.0, 0.3});
  ASSERT_TRUE(back.has_value());
  expect_colour(pixel_at(out, *back), palette_.net, 0, "back net");
  // Turn round: the own goal is sky-blue.
  const CameraPose behind = camera_.pose({-1.0, 0.0, 3.14159265358979323846}, 0.0, 0.0);
  renderer.render(world, behind, out);
  const auto own_post = camera_.project(behind, {-2.96, -0.7, 0.4});
  ASSERT_TRUE(own_post.has_value());
  expect_colour(pixel_at(out, *own_post), palette_.sky_blue_goal, 0, "own post");
}

TEST_F(RendererTest, NoiseAndBrightnessAreSeededAndShaped) {
  const sim::WorldState world = test_scenes::paper_case2();
  cv::Mat clean;
  Renderer(camera_).render(world, clean);
  RendererConfig config;
  config.noise_sigma = 8.0;
  config.seed = 42;
  cv::Mat a;
  cv::Mat b;
  cv::Mat c;
  Renderer(camera_, config).render(world, a);
  Renderer(camera_, config).render(world, b);
  config.seed = 43;
  Renderer(camera_, config).render(world, c);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "same seed, same frame";
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0) << "another seed, other noise";
  cv::Mat diff;
  a.convertTo(diff, CV_32F);
  cv::Mat clean_f;
  clean.convertTo(clean_f, CV_32F);
  diff -= clean_f;
  cv::Scalar mean;
  cv::Scalar stddev;
  cv::meanStdDev(diff.reshape(1), mean, stddev);
  EXPECT_NEAR(mean[0], 0.0, 0.5);
  EXPECT_NEAR(stddev[0], 8.0, 1.0);  // saturation at 0/255 trims it a little

  RendererConfig dim;
  dim.brightness = 0.5;
  cv::Mat dark;
  Renderer(camera_, dim).render(world, dark);
  const auto& p = dark.at<cv::Vec3b>(470, 320);
  EXPECT_NEAR(p[1], palette_.carpet.g / 2, 1);
}

TEST_F(RendererTest, TextureFollowsTheWorldsField) {
  Renderer renderer(camera_);
  sim::WorldState world = test_scenes::world_at(-1.0, 0.0, 0.0);
  world.field.width = 3.0;  // a narrower field: the side line moves in to y = 1.5
  const CameraPose pose = camera_.pose(world.attacker, 60.0 * kDeg, 20.0 * kDeg);
  cv::Mat out;
  renderer.render(world, pose, out);
  const auto line = camera_.project(pose, {0.5, 1.5, 0.0});
  ASSERT_TRUE(line.has_value());
  expect_colour(pixel_at(out, *line), palette_.line, 0, "moved side line");
}

}  // namespace
}  // namespace cdemo::vision
