#include "cdemo/robot_model/perception_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/sim/ground_truth.hpp"

namespace cdemo::robot_model {
namespace {

void check(bool condition, const std::string& key, const std::string& reason) {
  if (!condition) throw core::ConfigError(key, reason);
}

void validate_ball_bins(const std::vector<BallErrorBin>& bins, const std::string& name) {
  check(!bins.empty(), name, "must have at least one bin");
  double previous = 0.0;
  for (std::size_t i = 0; i < bins.size(); ++i) {
    const auto& b = bins[i];
    const std::string key = name + "[" + std::to_string(i) + "]";
    check(std::isfinite(b.max_distance_m) && b.max_distance_m > previous, key + ".max_distance_m",
          "must increase from bin to bin");
    check(b.detect_rate >= 0.0 && b.detect_rate <= 1.0, key + ".detect_rate", "must be in [0, 1]");
    check(std::isfinite(b.distance_bias) && std::abs(b.distance_bias) < 1.0, key + ".distance_bias",
          "must be in (-1, 1)");
    check(std::isfinite(b.distance_sd) && b.distance_sd >= 0.0 && b.distance_sd < 1.0,
          key + ".distance_sd", "must be in [0, 1)");
    check(std::isfinite(b.bearing_sd_rad) && b.bearing_sd_rad >= 0.0 && b.bearing_sd_rad < 1.0,
          key + ".bearing_sd_rad", "must be in [0, 1) rad");
    previous = b.max_distance_m;
  }
}

// Inverse CDF of the quantile table at probability u in [0, 1], linear between knots.
double sample_quantiles(const std::vector<double>& q, double u) {
  const double x = u * static_cast<double>(q.size() - 1);
  const auto k = std::min(static_cast<std::size_t>(x), q.size() - 2);
  const double f = x - static_cast<double>(k);
  return q[k] + f * (q[k + 1] - q[k]);
}

double cross(const geometry::Vec2& a, const geometry::Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

void PerceptionErrorModel::validate() const {
  validate_ball_bins(ball.top, "ball.top");
  validate_ball_bins(ball.bottom, "ball.bottom");
  check(ball.hidden_detect_rate >= 0.0 && ball.hidden_detect_rate <= 1.0, "ball.hidden_detect_rate",
        "must be in [0, 1]");
  check(free_space_error_share >= 0.0 && free_space_error_share <= 1.0, "free_space_error_share",
        "must be in [0, 1]");
  check(!free_space.empty(), "free_space", "must have at least one bin");
  double previous = -1.0;
  for (std::size_t i = 0; i < free_space.size(); ++i) {
    const auto& b = free_space[i];
    const std::string key = "free_space[" + std::to_string(i) + "]";
    check(std::isfinite(b.max_true_m) && b.max_true_m > previous, key + ".max_true_m",
          "must increase from bin to bin");
    check(b.error_quantiles_m.size() >= 2, key + ".error_quantiles_m",
          "needs at least two quantiles");
    check(std::is_sorted(b.error_quantiles_m.begin(), b.error_quantiles_m.end()),
          key + ".error_quantiles_m", "must not decrease");
    for (double q : b.error_quantiles_m) {
      check(std::isfinite(q) && std::abs(q) <= 20.0, key + ".error_quantiles_m",
            "must be finite metres within 20 m");
    }
    previous = b.max_true_m;
  }
}

bool ball_hidden(const sim::WorldState& world, const geometry::Vec2& eye,
                 const geometry::Vec2& ball) {
  const geometry::Vec2 d = ball - eye;
  const double length = d.norm();
  if (length < 1e-9) return false;
  const geometry::Vec2 u = d / length;
  for (const auto& defender : world.defenders) {
    const geometry::Vec2 f = defender.position - eye;
    const double along = f.dot(u);
    if (along <= 0.0 || along >= length) continue;  // behind the eye or beyond the ball
    if (std::abs(cross(u, f)) < world.body.radius) return true;
  }
  return false;
}

ModelledFreeSpace::ModelledFreeSpace(const sim::Simulator& simulator,
                                     const core::DecisionConfig& decision,
                                     const PerceptionErrorModel& model, std::uint64_t seed)
    : sim_(simulator), decision_(decision), model_(model), rng_(seed) {
  model_.validate();
}

void perturb_slots(const std::vector<float>& truth, const PerceptionErrorModel& model,
                   double max_range_m, std::mt19937_64& rng, std::vector<float>& out) {
  out.resize(truth.size());
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const bool with_errors = uniform(rng) < model.free_space_error_share;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double t = truth[i];
    const auto& bin =
        bin_for(model.free_space, t, [](const FreeSpaceErrorBin& b) { return b.max_true_m; });
    const double u = uniform(rng);
    const double measured = with_errors ? t + sample_quantiles(bin.error_quantiles_m, u) : t;
    out[i] = static_cast<float>(std::clamp(measured, 0.0, max_range_m));
  }
}

void ModelledFreeSpace::finish(std::vector<float>& slot_dist) const {
  const auto& world = sim_.world();
  const auto truth = sim::observe_truth(world, decision_, world.attacker);
  perturb_slots(truth.slot_dist, model_, decision_.max_range_m, rng_, slot_dist);
}

ModelledBallPercepts::ModelledBallPercepts(const sim::Simulator& simulator,
                                           const PerceptionErrorModel& model, std::uint64_t seed)
    : sim_(simulator),
      model_(model),
      top_(vision::nao_top_camera()),
      bottom_(vision::nao_bottom_camera()),
      rng_(seed) {
  model_.validate();
}

std::optional<vision::BallPercept> ModelledBallPercepts::detect(const cv::Mat& /*image*/,
                                                                hardware::CameraId camera,
                                                                double head_pan, double head_tilt) {
  const auto& world = sim_.world();
  const vision::CameraModel& model = camera == hardware::CameraId::kTop ? top_ : bottom_;
  const vision::CameraPose pose = model.pose(world.attacker, head_pan, head_tilt);
  const Eigen::Vector3d centre(world.ball.x(), world.ball.y(), geometry::kBallRadius);
  if (!model.project(pose, centre)) return std::nullopt;
  const geometry::Vec2 relative = geometry::to_local(world.attacker, world.ball);
  const double distance = relative.norm();
  const auto& bins = camera == hardware::CameraId::kTop ? model_.ball.top : model_.ball.bottom;
  const auto& bin = bin_for(bins, distance, [](const BallErrorBin& b) { return b.max_distance_m; });
  const bool hidden = ball_hidden(world, world.attacker.position(), world.ball);
  if (uniform_(rng_) >= (hidden ? model_.ball.hidden_detect_rate : bin.detect_rate)) {
    return std::nullopt;
  }
  const double seen_distance =
      std::max(0.05, distance * (1.0 + bin.distance_bias + bin.distance_sd * normal_(rng_)));
  const double seen_bearing =
      std::atan2(relative.y(), relative.x()) + bin.bearing_sd_rad * normal_(rng_);
  vision::BallPercept percept;
  percept.position = seen_distance * geometry::unit_vector(seen_bearing);
  percept.distance = seen_distance;
  percept.bearing = seen_bearing;
  // What a calibrated detector reports: the measured spread, radial and across.
  const double radial = std::max(0.01, distance * bin.distance_sd);
  const double across = std::max(0.01, distance * bin.bearing_sd_rad);
  const Eigen::Vector2d e(std::cos(seen_bearing), std::sin(seen_bearing));
  const Eigen::Vector2d n(-e.y(), e.x());
  percept.covariance = radial * radial * e * e.transpose() + across * across * n * n.transpose();
  return percept;
}

}  // namespace cdemo::robot_model
