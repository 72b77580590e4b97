#include "cdemo/robot_model/measure.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "cdemo/core/similarity.hpp"
#include "cdemo/sim/ground_truth.hpp"
#include "cdemo/util/statistics.hpp"
#include "cdemo/vision/ball_detector.hpp"
#include "cdemo/vision/free_space_detector.hpp"
#include "cdemo/vision/renderer.hpp"

namespace cdemo::robot_model {
namespace {

constexpr double kPi = std::numbers::pi;

struct BallErrors {
  std::vector<double> relative_distance;
  std::vector<double> bearing;
};

// One camera's detections per distance bin.
struct CameraTally {
  std::vector<BallBinCount> counts;
  std::vector<BallErrors> errors;
};

std::size_t bin_index(const std::vector<double>& bounds, double value) {
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    if (value <= bounds[i]) return i;
  }
  return bounds.size() - 1;
}

bool free_of_defenders(const sim::WorldState& world, const geometry::Vec2& p, double clearance) {
  return std::all_of(world.defenders.begin(), world.defenders.end(), [&](const auto& d) {
    return (d.position - p).norm() > world.body.radius + clearance;
  });
}

class Placer {
 public:
  explicit Placer(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int index(std::size_t n) {
    return std::uniform_int_distribution<int>(0, static_cast<int>(n) - 1)(rng_);
  }
  std::mt19937_64& rng() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

// A robot pose on the field clear of the defenders; heading drawn by `heading`.
template <typename Heading>
geometry::Pose2 draw_pose(Placer& placer, const sim::WorldState& world, Heading heading) {
  for (;;) {
    const geometry::Vec2 p(placer.uniform(-2.6, 2.6), placer.uniform(-1.8, 1.8));
    if (free_of_defenders(world, p, 0.05)) return {p.x(), p.y(), heading(p)};
  }
}

void tally_ball(const MeasureConfig& config, const std::vector<sim::WorldState>& worlds,
                Measurement& out, CameraTally& top, CameraTally& bottom) {
  Placer placer(config.seed);
  vision::CameraModel top_camera(vision::nao_top_camera());
  vision::CameraModel bottom_camera(vision::nao_bottom_camera());
  vision::Renderer top_renderer(top_camera);
  vision::Renderer bottom_renderer(bottom_camera);
  vision::BallDetector top_detector(top_camera);
  vision::BallDetector bottom_detector(bottom_camera);
  cv::Mat image;
  const std::array<double, 2> tilts = {0.35, 0.15};  // the FSM's search tilts
  for (int n = 0; n < config.ball_samples; ++n) {
    sim::WorldState world = worlds[static_cast<std::size_t>(placer.index(worlds.size()))];
    world.attacker =
        draw_pose(placer, world, [&](const geometry::Vec2&) { return placer.uniform(-kPi, kPi); });
    // A distance bin first, then a distance in it: every bin gets samples.
    const auto b = static_cast<std::size_t>(placer.index(config.ball_bins.size()));
    const double lo = b == 0 ? 0.12 : config.ball_bins[b - 1];
    const double distance = placer.uniform(lo, config.ball_bins[b]);
    const double bearing = placer.uniform(-1.0, 1.0);
    world.ball = world.attacker.position() +
                 distance * geometry::unit_vector(world.attacker.heading + bearing);
    if (!free_of_defenders(world, world.ball, geometry::kBallRadius)) continue;
    world.head_tilt = tilts[static_cast<std::size_t>(placer.index(tilts.size()))];
    world.head_pan = std::clamp(bearing + placer.uniform(-0.35, 0.35), -2.0, 2.0);
    const geometry::Vec2 relative = geometry::to_local(world.attacker, world.ball);
    const bool hidden = ball_hidden(world, world.attacker.position(), world.ball);
    for (int c = 0; c < 2; ++c) {
      const bool is_top = c == 0;
      auto& camera = is_top ? top_camera : bottom_camera;
      (is_top ? top_renderer : bottom_renderer).render(world, image);
      auto& detector = is_top ? top_detector : bottom_detector;
      const auto percept =
          detector.detect(image, camera.pose_in_robot_frame(world.head_pan, world.head_tilt));
      const auto pose = camera.pose(world.attacker, world.head_pan, world.head_tilt);
      const bool in_view =
          camera.project(pose, {world.ball.x(), world.ball.y(), geometry::kBallRadius}).has_value();
      const bool near_truth = percept && (percept->position - relative).norm() < 0.5;
      if (percept && (!in_view || !near_truth)) ++out.false_detections;
      if (!in_view) continue;
      if (hidden) {
        ++out.hidden_in_view;
        out.hidden_detected += near_truth ? 1 : 0;
        continue;
      }
      auto& tally = is_top ? top : bottom;
      const auto i = bin_index(config.ball_bins, distance);
      ++tally.counts[i].in_view;
      if (!near_truth) continue;
      ++tally.counts[i].detected;
      tally.errors[i].relative_distance.push_back(percept->distance / relative.norm() - 1.0);
      tally.errors[i].bearing.push_back(
          geometry::normalize_angle(percept->bearing - std::atan2(relative.y(), relative.x())));
    }
  }
}

std::vector<BallErrorBin> fit_ball(const MeasureConfig& config, const CameraTally& tally) {
  std::vector<BallErrorBin> bins;
  for (std::size_t i = 0; i < config.ball_bins.size(); ++i) {
    BallErrorBin bin;
    bin.max_distance_m = config.ball_bins[i];
    const auto& count = tally.counts[i];
    bin.detect_rate = count.in_view > 0 ? static_cast<double>(count.detected) / count.in_view : 0.0;
    const auto d = util::mean_and_std(tally.errors[i].relative_distance);
    const auto b = util::mean_and_std(tally.errors[i].bearing);
    bin.distance_bias = d.mean;
    bin.distance_sd = d.std;
    bin.bearing_sd_rad = std::sqrt(b.std * b.std + b.mean * b.mean);
    bins.push_back(bin);
  }
  return bins;
}

struct ScanPair {
  std::vector<float> truth;
  std::vector<float> vision;
};

std::vector<ScanPair> scan_pairs(const MeasureConfig& config,
                                 const std::vector<sim::WorldState>& worlds,
                                 const std::function<void(int, int)>& progress, int done,
                                 int total) {
  Placer placer(config.seed ^ 0x5bd1e995ULL);
  vision::CameraModel camera(vision::nao_top_camera());
  vision::Renderer renderer(camera);
  vision::FreeSpaceAccumulator accumulator(camera, config.decision);
  cv::Mat image;
  std::vector<ScanPair> pairs;
  for (int n = 0; n < config.scans; ++n) {
    sim::WorldState world = worlds[static_cast<std::size_t>(placer.index(worlds.size()))];
    // At a decision the robot faces the opponent half, roughly.
    world.attacker = draw_pose(placer, world, [&](const geometry::Vec2& p) {
      const geometry::Vec2 to_goal = world.field.opponent_goal_centre() - p;
      return std::atan2(to_goal.y(), to_goal.x()) + placer.uniform(-1.2, 1.2);
    });
    world.ball = world.attacker.position() + 0.2 * geometry::unit_vector(world.attacker.heading);
    accumulator.begin();
    world.head_tilt = vision::kScanTilt;
    for (double pan : vision::kScanPans) {
      world.head_pan = pan;
      renderer.render(world, image);
      (void)accumulator.add_frame(image, camera.pose_in_robot_frame(pan, world.head_tilt));
    }
    ScanPair pair;
    accumulator.finish(pair.vision);
    pair.truth = sim::observe_truth(world, config.decision, world.attacker).slot_dist;
    pairs.push_back(std::move(pair));
    if (progress && n % 20 == 0) progress(done + n, total);
  }
  return pairs;
}

void fit_free_space(const MeasureConfig& config, const std::vector<ScanPair>& pairs,
                    Measurement& out) {
  std::vector<std::vector<double>> errors(config.free_space_bins.size());
  for (const auto& p : pairs) {
    for (std::size_t s = 0; s < p.truth.size(); ++s) {
      errors[bin_index(config.free_space_bins, p.truth[s])].push_back(p.vision[s] - p.truth[s]);
    }
  }
  out.free_space_counts.clear();
  for (std::size_t i = 0; i < errors.size(); ++i) {
    auto& e = errors[i];
    std::sort(e.begin(), e.end());
    out.free_space_counts.push_back(static_cast<int>(e.size()));
    FreeSpaceErrorBin bin;
    bin.max_true_m = config.free_space_bins[i];
    for (int k = 0; k < config.quantiles; ++k) {
      const double p = static_cast<double>(k) / (config.quantiles - 1);
      bin.error_quantiles_m.push_back(e.empty() ? 0.0 : quantile_of_sorted(e, p));
    }
    out.model.free_space.push_back(std::move(bin));
  }
}

core::ObservedState slots_only(const std::vector<float>& slots) {
  core::ObservedState s;
  s.slot_dist = slots;
  s.goal_flags.assign(slots.size(), 0);
  return s;
}

std::vector<double> model_similarities(const MeasureConfig& config,
                                       const std::vector<ScanPair>& pairs,
                                       const PerceptionErrorModel& model) {
  core::StateSimilarity similarity(config.decision);
  std::mt19937_64 rng(config.seed ^ 0x27d4eb2fULL);
  std::vector<float> modelled;
  std::vector<double> out;
  for (const auto& p : pairs) {
    perturb_slots(p.truth, model, config.decision.max_range_m, rng, modelled);
    out.push_back(similarity.similarity(slots_only(modelled), slots_only(p.truth)));
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Largest gap between the two distributions' quantiles (0.05 .. 0.95).
double quantile_gap(const std::vector<double>& a, const std::vector<double>& b) {
  double gap = 0.0;
  for (int k = 1; k < 20; ++k) {
    gap =
        std::max(gap, std::abs(quantile_of_sorted(a, k / 20.0) - quantile_of_sorted(b, k / 20.0)));
  }
  return gap;
}

// The camera's similarities, and the correlation whose model spreads most like them.
void compare_similarity(const MeasureConfig& config, const std::vector<ScanPair>& pairs,
                        Measurement& out) {
  core::StateSimilarity similarity(config.decision);
  for (const auto& p : pairs) {
    out.vision_similarity.push_back(
        similarity.similarity(slots_only(p.vision), slots_only(p.truth)));
  }
  std::sort(out.vision_similarity.begin(), out.vision_similarity.end());
  double best_gap = 2.0;
  for (int k = 0; k <= 20; ++k) {
    PerceptionErrorModel candidate = out.model;
    candidate.free_space_error_share = k / 20.0;
    auto spread = model_similarities(config, pairs, candidate);
    const double gap = quantile_gap(spread, out.vision_similarity);
    if (gap < best_gap) {
      best_gap = gap;
      out.model.free_space_error_share = candidate.free_space_error_share;
      out.model_similarity = std::move(spread);
    }
  }
}

}  // namespace

void MeasureConfig::validate() const {
  if (scenarios.empty()) throw std::invalid_argument("MeasureConfig.scenarios: none given");
  if (ball_samples < 100) throw std::invalid_argument("MeasureConfig.ball_samples: must be >= 100");
  if (scans < 20) throw std::invalid_argument("MeasureConfig.scans: must be >= 20");
  if (quantiles < 2) throw std::invalid_argument("MeasureConfig.quantiles: must be >= 2");
  if (ball_bins.empty() || !std::is_sorted(ball_bins.begin(), ball_bins.end())) {
    throw std::invalid_argument("MeasureConfig.ball_bins: must be increasing");
  }
  if (free_space_bins.empty() || !std::is_sorted(free_space_bins.begin(), free_space_bins.end())) {
    throw std::invalid_argument("MeasureConfig.free_space_bins: must be increasing");
  }
  decision.validate();
}

double quantile_of_sorted(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const double x = std::clamp(p, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
  const auto k = static_cast<std::size_t>(x);
  if (k + 1 >= sorted.size()) return sorted.back();
  return sorted[k] + (x - static_cast<double>(k)) * (sorted[k + 1] - sorted[k]);
}

Measurement measure_perception(const MeasureConfig& config,
                               const std::function<void(int, int)>& progress) {
  config.validate();
  const auto start = std::chrono::steady_clock::now();
  std::vector<sim::WorldState> worlds;
  for (const auto& s : config.scenarios) worlds.push_back(sim::initial_world(s));
  Measurement out;
  CameraTally top{std::vector<BallBinCount>(config.ball_bins.size()),
                  std::vector<BallErrors>(config.ball_bins.size())};
  CameraTally bottom = top;
  const int total = config.ball_samples + config.scans;
  if (progress) progress(0, total);
  tally_ball(config, worlds, out, top, bottom);
  out.top_counts = top.counts;
  out.bottom_counts = bottom.counts;
  out.model.ball.top = fit_ball(config, top);
  out.model.ball.bottom = fit_ball(config, bottom);
  out.model.ball.hidden_detect_rate =
      out.hidden_in_view > 0 ? static_cast<double>(out.hidden_detected) / out.hidden_in_view : 0.0;
  const auto pairs = scan_pairs(config, worlds, progress, config.ball_samples, total);
  fit_free_space(config, pairs, out);
  compare_similarity(config, pairs, out);
  if (progress) progress(total, total);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::string format_measurement(const Measurement& m) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(3);
  o << "| camera | distance up to (m) | in view | detected | distance bias | distance sd | "
       "bearing sd (rad) |\n|---|---|---|---|---|---|---|\n";
  for (int c = 0; c < 2; ++c) {
    const auto& bins = c == 0 ? m.model.ball.top : m.model.ball.bottom;
    const auto& counts = c == 0 ? m.top_counts : m.bottom_counts;
    for (std::size_t i = 0; i < bins.size(); ++i) {
      o << "| " << (c == 0 ? "top" : "bottom") << " | " << bins[i].max_distance_m << " | "
        << counts[i].in_view << " | " << bins[i].detect_rate << " | " << bins[i].distance_bias
        << " | " << bins[i].distance_sd << " | " << bins[i].bearing_sd_rad << " |\n";
    }
  }
  o << "\nBall behind a robot, centre in view: " << m.hidden_detected << " of " << m.hidden_in_view
    << " found; false detections: " << m.false_detections << "\n\n";
  o << "| true slot range up to (m) | slots | error p5 | p25 | median | p75 | p95 |\n"
       "|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < m.model.free_space.size(); ++i) {
    const auto& q = m.model.free_space[i].error_quantiles_m;
    const auto at = [&](double p) {
      std::vector<double> v(q.begin(), q.end());
      return quantile_of_sorted(v, p);
    };
    o << "| " << m.model.free_space[i].max_true_m << " | " << m.free_space_counts[i] << " | "
      << at(0.05) << " | " << at(0.25) << " | " << at(0.5) << " | " << at(0.75) << " | " << at(0.95)
      << " |\n";
  }
  o << "\n| similarity to the true state | p10 | p25 | median | p75 | p90 |\n"
       "|---|---|---|---|---|---|\n";
  for (int c = 0; c < 2; ++c) {
    const auto& v = c == 0 ? m.vision_similarity : m.model_similarity;
    o << "| " << (c == 0 ? "camera (visual sonar)" : "model") << " | " << quantile_of_sorted(v, 0.1)
      << " | " << quantile_of_sorted(v, 0.25) << " | " << quantile_of_sorted(v, 0.5) << " | "
      << quantile_of_sorted(v, 0.75) << " | " << quantile_of_sorted(v, 0.9) << " |\n";
  }
  o << "\nShare of scans with free-space errors (fitted): " << m.model.free_space_error_share
    << "\n";
  o.precision(1);
  o << "\nMeasured in " << m.seconds << " s.\n";
  return o.str();
}

std::string model_to_cpp(const PerceptionErrorModel& model) {
  std::ostringstream o;
  o.precision(6);
  o << "  PerceptionErrorModel m;\n";
  for (int c = 0; c < 2; ++c) {
    const auto& bins = c == 0 ? model.ball.top : model.ball.bottom;
    o << "  m.ball." << (c == 0 ? "top" : "bottom") << " = {\n";
    for (const auto& b : bins) {
      o << "      {" << b.max_distance_m << ", " << b.detect_rate << ", " << b.distance_bias << ", "
        << b.distance_sd << ", " << b.bearing_sd_rad << "},\n";
    }
    o << "  };\n";
  }
  o << "  m.ball.hidden_detect_rate = " << model.ball.hidden_detect_rate << ";\n";
  o << "  m.free_space_error_share = " << model.free_space_error_share << ";\n";
  o << "  m.free_space = {\n";
  for (const auto& b : model.free_space) {
    o << "      {" << b.max_true_m << ", {";
    for (std::size_t i = 0; i < b.error_quantiles_m.size(); ++i) {
      o << (i ? ", " : "") << b.error_quantiles_m[i];
    }
    o << "}},\n";
  }
  o << "  };\n  return m;\n";
  return o.str();
}

}  // namespace cdemo::robot_model
