#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cdemo/behavior/perception.hpp"
#include "cdemo/core/decision_config.hpp"
#include "cdemo/sim/simulator.hpp"
#include "cdemo/vision/camera.hpp"

// A model of the robot's perception errors, measured from the real pipeline (renderer,
// ball detector, visual sonar; measure.hpp), and the two percept sources that play it
// over the simulator's truth without rendering. A teacher's rollouts run the robot's
// own FSM on them, so that the robot's camera-driven skills are judged at a fraction of
// the camera's cost (docs/simulation.md, "The perception error model").
namespace cdemo::robot_model {

// The ball detector at true distances up to max_distance_m (and above the previous bin's).
struct BallErrorBin {
  double max_distance_m = 0.0;
  // Share of images with the ball's centre in view, not hidden behind a robot, that the
  // detector finds it in.
  double detect_rate = 1.0;
  // Relative distance error (percept / truth - 1): mean and standard deviation.
  double distance_bias = 0.0;
  double distance_sd = 0.0;
  double bearing_sd_rad = 0.0;  // bearing error (percept - truth)
};

struct BallErrorModel {
  std::vector<BallErrorBin> top;     // increasing max_distance_m
  std::vector<BallErrorBin> bottom;  // increasing max_distance_m
  // Share of images with the ball's centre in view behind a robot that still find it.
  double hidden_detect_rate = 0.0;
};

// The visual sonar's range in a slot whose true range (observe_truth) lies in this bin:
// measured minus true, as quantiles at probabilities k / (n - 1), k = 0..n-1.
struct FreeSpaceErrorBin {
  double max_true_m = 0.0;
  std::vector<double> error_quantiles_m;
};

struct PerceptionErrorModel {
  BallErrorModel ball;
  std::vector<FreeSpaceErrorBin> free_space;  // increasing max_true_m; the last at max range
  // The sonar's errors come in some scans, not spread over all: per-slot draws from the
  // tables above in every scan make states less like the truth than the camera's are.
  // So a scan has the tables' errors with this probability and none otherwise, fitted
  // so that the model's states spread like the camera's (measure.hpp).
  double free_space_error_share = 1.0;

  // Throws core::ConfigError naming the first invalid field.
  void validate() const;
  // The model measured on this code's renderer and detectors (measure.hpp); regenerate
  // with `cdemo_perception_model --cpp`. A test checks that a fresh measurement still
  // agrees with it.
  [[nodiscard]] static PerceptionErrorModel measured_defaults();
};

// The free-space source of the rollouts: the true slot ranges at the robot's pose
// (observe_truth) with the visual sonar's measured errors.
class ModelledFreeSpace final : public behavior::FreeSpaceSource {
 public:
  ModelledFreeSpace(const sim::Simulator& simulator, const core::DecisionConfig& decision,
                    const PerceptionErrorModel& model, std::uint64_t seed);
  void begin() override { frames_ = 0; }
  void add_frame(const cv::Mat& /*image*/, double /*pan*/, double /*tilt*/) override { ++frames_; }
  void finish(std::vector<float>& slot_dist) const override;
  [[nodiscard]] int frame_count() const override { return frames_; }

 private:
  const sim::Simulator& sim_;
  core::DecisionConfig decision_;
  const PerceptionErrorModel& model_;
  mutable std::mt19937_64 rng_;
  int frames_ = 0;
};

// The ball source of the rollouts: the true ball, seen when its centre is in the
// camera's image, with the detector's measured detection rate and errors.
class ModelledBallPercepts final : public behavior::BallPerceptSource {
 public:
  ModelledBallPercepts(const sim::Simulator& simulator, const PerceptionErrorModel& model,
                       std::uint64_t seed);
  [[nodiscard]] std::optional<vision::BallPercept> detect(const cv::Mat& image,
                                                          hardware::CameraId camera,
                                                          double head_pan,
                                                          double head_tilt) override;

 private:
  const sim::Simulator& sim_;
  const PerceptionErrorModel& model_;
  vision::CameraModel top_;
  vision::CameraModel bottom_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

// The visual sonar's errors applied to true slot ranges: what ModelledFreeSpace reports.
void perturb_slots(const std::vector<float>& truth, const PerceptionErrorModel& model,
                   double max_range_m, std::mt19937_64& rng, std::vector<float>& out);

// True when a robot's footprint lies between `eye` and `ball` (field frame): the
// renderer draws robots over a ball behind them.
[[nodiscard]] bool ball_hidden(const sim::WorldState& world, const geometry::Vec2& eye,
                               const geometry::Vec2& ball);

// The bin for `value` (the first whose bound is >= value; the last beyond).
template <typename Bin, typename Bound>
[[nodiscard]] const Bin& bin_for(const std::vector<Bin>& bins, double value, Bound bound) {
  for (const auto& b : bins) {
    if (value <= bound(b)) return b;
  }
  return bins.back();
}

}  // namespace cdemo::robot_model
