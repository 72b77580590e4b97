// Speed of the simulated camera, of visual-sonar detection and of the ball detector, one
// core, Release build.
// Run: build/<dir>/bench/vision_bench  (medians over 10 repetitions are reported; the ball
// detector's rows also give p10/p90 over the repetitions, and the run ends with the
// detector's cost over its floor, a plain read of the same scan-grid pixels).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/sim/pose_estimator.hpp"
#include "cdemo/util/statistics.hpp"
#include "cdemo/vision/ball_detector.hpp"
#include "cdemo/vision/camera.hpp"
#include "cdemo/vision/free_space_detector.hpp"
#include "cdemo/vision/perception.hpp"
#include "cdemo/vision/renderer.hpp"

namespace {

using cdemo::vision::CameraModel;
using cdemo::vision::kScanPans;
using cdemo::vision::kScanTilt;

// Paper case 1 as placed by hand in tests/vision/scenes.hpp.
cdemo::sim::WorldState case1() {
  cdemo::sim::WorldState w;
  w.attacker = {-1.2, 0.0, 0.0};
  w.head_tilt = kScanTilt;
  w.ball = Eigen::Vector2d(-1.05, 0.0);
  auto defender = [](double x, double y) {
    cdemo::sim::Defender d;
    d.position = Eigen::Vector2d(x, y);
    d.heading = std::numbers::pi;
    return d;
  };
  w.defenders = {defender(0.35, 0.52), defender(0.35, -0.52), defender(1.2, 1.125)};
  return w;
}

void BM_DetectFrame(benchmark::State& state) {
  const CameraModel camera;
  cdemo::vision::Renderer renderer(camera);
  cdemo::vision::FreeSpaceDetector detector(camera);
  auto world = case1();
  world.head_pan = kScanPans[static_cast<std::size_t>(state.range(0))];
  cv::Mat image;
  renderer.render(world, image);
  const auto pose = camera.pose_in_robot_frame(world.head_pan, world.head_tilt);
  for (auto _ : state) {
    auto points = detector.detect(image, pose);
    benchmark::DoNotOptimize(points.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_DetectFrame)
    ->DenseRange(0, 4)
    ->ArgName("pan_index")
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

// The floor under free-space detection: a bare pass over the same scan grid (every 5th
// column, every 2nd row, bottom up per column as the detector reads it), summing the
// three channels of each sample and nothing else.
void BM_FreeSpaceGridFloor(benchmark::State& state) {
  const CameraModel camera;
  cdemo::vision::Renderer renderer(camera);
  auto world = case1();
  world.head_pan = kScanPans[2];
  cv::Mat image;
  renderer.render(world, image);
  const cdemo::vision::FreeSpaceConfig config;
  for (auto _ : state) {
    unsigned sum = 0;
    for (int u = config.column_step / 2; u < image.cols; u += config.column_step) {
      for (int v = image.rows - 1; v >= 0; v -= config.row_step) {
        const std::uint8_t* p = image.ptr<std::uint8_t>(v) + 3 * u;
        sum += p[0] + p[1] + p[2];
      }
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_FreeSpaceGridFloor)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

void BM_RenderFrame(benchmark::State& state) {
  const CameraModel camera;
  cdemo::vision::RendererConfig config;
  config.noise_sigma = static_cast<double>(state.range(0));
  cdemo::vision::Renderer renderer(camera, config);
  auto world = case1();
  cv::Mat image;
  std::size_t i = 0;
  for (auto _ : state) {
    world.head_pan = kScanPans[i++ % kScanPans.size()];
    renderer.render(world, image);
    benchmark::DoNotOptimize(image.data);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_RenderFrame)
    ->Arg(0)
    ->Arg(6)
    ->ArgName("noise_sigma")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

// One decision point's perception: render and detect five head pans, merge into slots and
// build the observed state from a noisy pose estimate.
void BM_HeadPanScan(benchmark::State& state) {
  const CameraModel camera;
  const cdemo::core::DecisionConfig decision;
  cdemo::vision::Renderer renderer(camera);
  cdemo::vision::FreeSpaceAccumulator acc(camera, decision);
  cdemo::sim::PoseEstimator estimator({}, 1);
  auto world = case1();
  cv::Mat image;
  std::vector<float> slots;
  for (auto _ : state) {
    acc.begin();
    for (double pan : kScanPans) {
      world.head_pan = pan;
      renderer.render(world, image);
      (void)acc.add_frame(image, camera.pose_in_robot_frame(pan, world.head_tilt));
    }
    acc.finish(slots);
    auto observed = cdemo::vision::make_observed_state(slots, estimator.estimate(world.attacker),
                                                       world.field, decision);
    benchmark::DoNotOptimize(observed.slot_dist.data());
  }
}
BENCHMARK(BM_HeadPanScan)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

double p10(const std::vector<double>& v) { return cdemo::util::percentile(v, 0.1); }
double p90(const std::vector<double>& v) { return cdemo::util::percentile(v, 0.9); }

// One image of the search: the ball `range(0)` cm straight ahead, the top camera at the
// search tilt (the ball far) or the bottom one (near), carpet and lines around it.
struct BallFrame {
  CameraModel camera;
  cv::Mat image;
  cdemo::vision::CameraPose pose;

  explicit BallFrame(double distance_m)
      : camera(distance_m < 0.6 ? cdemo::vision::nao_bottom_camera()
                                : cdemo::vision::nao_top_camera()) {
    cdemo::vision::RendererConfig config;
    config.noise_sigma = 6.0;
    cdemo::vision::Renderer renderer(camera, config);
    auto world = case1();
    world.defenders.clear();
    world.head_pan = 0.0;
    world.head_tilt = 0.35;
    world.ball = world.attacker.position() + Eigen::Vector2d(distance_m, 0.0);
    renderer.render(world, image);
    pose = camera.pose_in_robot_frame(world.head_pan, world.head_tilt);
  }
};

void BM_BallDetect(benchmark::State& state) {
  const BallFrame frame(static_cast<double>(state.range(0)) / 100.0);
  cdemo::vision::BallDetector detector(frame.camera);
  for (auto _ : state) {
    auto percept = detector.detect(frame.image, frame.pose);
    benchmark::DoNotOptimize(percept);
  }
}

// The floor under the detector: reading the scan grid's pixels (every 4th column, every
// 2nd row) and nothing else. The detector does this plus a table look-up per pixel,
// blob labelling, the full-resolution pass over the blob and the fit.
void BM_BallGridFloor(benchmark::State& state) {
  const BallFrame frame(static_cast<double>(state.range(0)) / 100.0);
  const cdemo::vision::BallDetectorConfig config;
  for (auto _ : state) {
    unsigned sum = 0;
    for (int v = config.row_step / 2; v < frame.image.rows; v += config.row_step) {
      const std::uint8_t* row = frame.image.ptr<std::uint8_t>(v);
      for (int u = config.column_step / 2; u < frame.image.cols; u += config.column_step) {
        sum += row[3 * u] + row[3 * u + 1] + row[3 * u + 2];
      }
    }
    benchmark::DoNotOptimize(sum);
  }
}

void ball_args(benchmark::internal::Benchmark* b) {
  for (int cm : {30, 100, 300, 500}) b->Arg(cm);
  b->ArgName("ball_cm")
      ->Unit(benchmark::kMicrosecond)
      ->Repetitions(10)
      ->ComputeStatistics("p10", p10)
      ->ComputeStatistics("p90", p90)
      ->ReportAggregatesOnly(true);
}
BENCHMARK(BM_BallDetect)->Apply(ball_args);
BENCHMARK(BM_BallGridFloor)->Apply(ball_args);

// Prints as usual and keeps the medians, so that the run can end with detector / floor.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> medians;  // benchmark name without "_median" -> CPU time
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median") {
        medians[run.run_name.str()] = run.GetAdjustedCPUTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto grid_floor = reporter.medians.find("BM_FreeSpaceGridFloor/repeats:10");
  for (const auto& [name, detect] : reporter.medians) {
    if (name.find("BM_DetectFrame/") != 0 || grid_floor == reporter.medians.end()) continue;
    std::printf(
        "free-space detection %s: median CPU %.2f us (target 25 us: %s), floor (scan-grid "
        "read) %.2f us, ratio %.2fx\n",
        name.substr(15).c_str(), detect, detect <= 25.0 ? "met" : "NOT met", grid_floor->second,
        detect / grid_floor->second);
  }
  for (const auto& [name, detect] : reporter.medians) {
    const auto at = name.find("BM_BallDetect/");
    if (at != 0) continue;
    const std::string floor_name = "BM_BallGridFloor/" + name.substr(14);
    const auto floor = reporter.medians.find(floor_name);
    if (floor == reporter.medians.end() || floor->second <= 0.0) continue;
    std::printf(
        "ball detector %s: median CPU %.2f us, floor (scan-grid read) %.2f us, ratio %.1fx\n",
        name.substr(14).c_str(), detect, floor->second, detect / floor->second);
  }
  benchmark::Shutdown();
  return 0;
}
