// Speed of the simulated camera and of visual-sonar detection, one core, Release build.
// Run: build/<dir>/bench/vision_bench  (medians over 10 repetitions are reported).
#include <benchmark/benchmark.h>

#include <array>
#include <numbers>
#include <vector>

#include "cdemo/core/decision_config.hpp"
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
  cdemo::vision::PoseEstimator estimator({}, 1);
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

}  // namespace

BENCHMARK_MAIN();
