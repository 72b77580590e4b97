#include "cdemo/vision/perception.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "cdemo/core/free_space.hpp"
#include "cdemo/sim/pose_estimator.hpp"
#include "cdemo/vision/free_space_detector.hpp"
#include "cdemo/vision/renderer.hpp"
#include "scenes.hpp"

namespace cdemo::vision {
namespace {

using test_scenes::kDeg;
constexpr double kPi = 3.14159265358979323846;

std::vector<int> flagged(const core::ObservedState& state) {
  std::vector<int> out;
  for (std::size_t i = 0; i < state.goal_flags.size(); ++i) {
    if (state.goal_flags[i] != 0) out.push_back(static_cast<int>(i));
  }
  return out;
}

TEST(GoalFlags, FacingTheGoalFromTheCentre) {
  const core::DecisionConfig config;
  const std::vector<float> slots(15, 4.0F);
  const auto state = make_observed_state(slots, {0.0, 0.0, 0.0}, sim::FieldGeometry{}, config);
  ASSERT_TRUE(core::validate_state(state, config).ok());
  // Posts at +-atan(0.7 / 3) = +-13.1 degrees: slots 6 [-18, -6), 7 and 8 [6, 18).
  EXPECT_EQ(flagged(state), (std::vector<int>{6, 7, 8}));
  EXPECT_NEAR(state.goal_angle, 0.0, 1e-6);
  EXPECT_NEAR(state.goal_dist, 3.0, 1e-6);
}

TEST(GoalFlags, GoalToTheRightAndBehind) {
  const core::DecisionConfig config;
  const std::vector<float> slots(15, 4.0F);
  const sim::FieldGeometry field;
  // Facing +y from the centre: the goal is at -90 degrees, posts at -103.1 and -76.9.
  const auto right = make_observed_state(slots, {0.0, 0.0, 90.0 * kDeg}, field, config);
  EXPECT_EQ(flagged(right), (std::vector<int>{0, 1}));
  EXPECT_NEAR(right.goal_angle, -90.0 * kDeg, 1e-6);
  // Facing our own goal: no slot points at the opponent goal.
  const auto behind = make_observed_state(slots, {0.0, 0.0, kPi}, field, config);
  EXPECT_TRUE(flagged(behind).empty());
  EXPECT_TRUE(core::goal_behind(behind.goal_angle));
  ASSERT_TRUE(core::validate_state(behind, config).ok());
  // Close to the goal line the posts spread over many slots.
  const auto near = make_observed_state(slots, {2.5, 0.0, 0.0}, field, config);
  EXPECT_EQ(flagged(near), (std::vector<int>{2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
}

TEST(GoalFlags, FollowTheEstimatedPoseNotTheTruth) {
  const core::DecisionConfig config;
  const std::vector<float> slots(15, 4.0F);
  const sim::Pose2 truth{0.0, 0.0, 0.0};
  // A 10-degree heading error turns the flagged interval by 10 degrees.
  const sim::Pose2 estimate{0.0, 0.0, 10.0 * kDeg};
  const auto state = make_observed_state(slots, estimate, sim::FieldGeometry{}, config);
  EXPECT_EQ(flagged(state), (std::vector<int>{5, 6, 7}));
  EXPECT_NEAR(state.goal_angle, -10.0 * kDeg, 1e-6);
  (void)truth;
}

TEST(ObservedState, ClampsDistancesAndChecksTheSlotCount) {
  const core::DecisionConfig config;
  std::vector<float> slots(15, 2.0F);
  slots[0] = -1.0F;
  slots[1] = 9.0F;
  slots[2] = NAN;
  const auto state = make_observed_state(slots, {-1.0, 0.5, 0.2}, sim::FieldGeometry{}, config);
  EXPECT_EQ(state.slot_dist[0], 0.0F);
  EXPECT_EQ(state.slot_dist[1], 4.0F);
  EXPECT_EQ(state.slot_dist[2], 0.0F);
  EXPECT_TRUE(core::validate_state(state, config).ok());
  EXPECT_THROW((void)make_observed_state(std::vector<float>(14, 1.0F), {}, {}, config),
               std::invalid_argument);
}

TEST(ObservedState, FromRenderedScanIsValid) {
  const CameraModel camera;
  const core::DecisionConfig config;
  Renderer renderer(camera);
  FreeSpaceAccumulator acc(camera, config);
  sim::PoseEstimator estimator({}, 3);
  sim::WorldState world = test_scenes::paper_case1();
  cv::Mat image;
  acc.begin();
  for (double pan : kScanPans) {
    world.head_pan = pan;
    renderer.render(world, image);
    (void)acc.add_frame(image, camera.pose_in_robot_frame(pan, world.head_tilt));
  }
  const auto state =
      make_observed_state(acc.finish(), estimator.estimate(world.attacker), world.field, config);
  EXPECT_TRUE(core::validate_state(state, config).ok());
  // The goal is 4.2 m straight ahead: the middle slots are flagged.
  EXPECT_EQ(state.goal_flags[7], 1);
  EXPECT_NEAR(state.goal_dist, 4.2, 0.2);
}

TEST(BallInView, ByProjection) {
  const CameraModel camera;
  const CameraPose pose = camera.pose({0.0, 0.0, 0.0}, 0.0, kScanTilt);
  EXPECT_TRUE(ball_in_view(camera, pose, {1.5, 0.0}));
  EXPECT_TRUE(ball_in_view(camera, pose, {3.0, 0.5}));
  EXPECT_FALSE(ball_in_view(camera, pose, {-1.0, 0.0}));  // behind
  EXPECT_FALSE(ball_in_view(camera, pose, {1.0, 1.5}));   // outside the field of view
  EXPECT_FALSE(ball_in_view(camera, pose, {0.3, 0.0}));   // below the image at this tilt
  EXPECT_FALSE(ball_in_view(camera, pose, {4.5, 0.0}));   // farther than 4 m
  EXPECT_TRUE(ball_in_view(camera, pose, {4.5, 0.0}, 5.0));
  // Looking down at the feet finds the ball there.
  const CameraPose down = camera.pose({0.0, 0.0, 0.0}, 0.0, kHeadPitchMax);
  EXPECT_TRUE(ball_in_view(camera, down, {0.6, 0.0}));
}

}  // namespace
}  // namespace cdemo::vision
