#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/robot_model/perception_model.hpp"
#include "cdemo/sim/scenario.hpp"

// Measures the perception error model from the real pipeline: rendered camera images
// through the ball detector and the visual sonar, against the simulator's truth.
namespace cdemo::robot_model {

struct MeasureConfig {
  std::vector<sim::Scenario> scenarios;  // their defenders; the robot and ball are drawn
  int ball_samples = 3000;               // robot and ball placements (two images each)
  int scans = 400;                       // free-space pans of five images
  std::uint64_t seed = 1;
  core::DecisionConfig decision;
  // Upper bounds of the ball's distance bins (m), increasing.
  std::vector<double> ball_bins = {0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0};
  // Upper bounds of the true slot-range bins (m); the last one is the cap itself.
  std::vector<double> free_space_bins = {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 3.999, 4.0};
  int quantiles = 21;  // per free-space bin, at k / (quantiles - 1)

  void validate() const;  // throws std::invalid_argument naming the field
};

struct BallBinCount {
  int in_view = 0;   // images with the centre in view and not hidden
  int detected = 0;  // of those
};

struct Measurement {
  PerceptionErrorModel model;
  std::vector<BallBinCount> top_counts;
  std::vector<BallBinCount> bottom_counts;
  int hidden_in_view = 0;
  int hidden_detected = 0;
  int false_detections = 0;  // percepts with the centre out of view or 0.5 m off the truth
  std::vector<int> free_space_counts;  // slots per bin
  // Similarity (Algorithm 3, slots only: goal features from the true pose) of each
  // scan's vision state to the true state, and of the model's state to the true state,
  // sorted: the model should spread like the camera.
  std::vector<double> vision_similarity;
  std::vector<double> model_similarity;
  double seconds = 0.0;  // wall time of the measurement
};

// `progress` (may be empty) gets (done, total) work items. Throws std::invalid_argument
// for an invalid config.
[[nodiscard]] Measurement measure_perception(const MeasureConfig& config,
                                             const std::function<void(int, int)>& progress);

// The measurement as a Markdown table (docs/simulation.md), and the model as the C++
// body of PerceptionErrorModel::measured_defaults().
[[nodiscard]] std::string format_measurement(const Measurement& measurement);
[[nodiscard]] std::string model_to_cpp(const PerceptionErrorModel& model);

// The value at quantile p (0..1) of sorted values (linear between neighbours).
[[nodiscard]] double quantile_of_sorted(const std::vector<double>& sorted, double p);

}  // namespace cdemo::robot_model
