// Visual front end per 752x480 frame on one core: pyramid, KLT forward-backward, RANSAC,
// undistortion, detection of replacements, database insertion. Frames are a rendered textured
// plane under smooth homography motion (a ping-pong sequence, so motion stays continuous).
// Reported: Google Benchmark's mean plus per-frame median and 95th percentile counters, in
// wall time and in this thread's CPU time (the honest figure when the machine is shared).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include <opencv2/video/tracking.hpp>

#include "licd/core/cpu_timer.hpp"
#include "licd/vision/klt_tracker.hpp"
#include "synthetic_scene.hpp"

namespace {

const cv::Size kImage(752, 480);
const cv::Size kTexture(1100, 760);
constexpr int kFrames = 60;

// EuRoC cam0: the radial-tangential undistortion is iterative, so it is part of the cost.
licd::CameraModel euroc_camera() {
  licd::CameraIntrinsics in;
  in.width = kImage.width;
  in.height = kImage.height;
  in.fx = 458.654;
  in.fy = 457.296;
  in.cx = 367.215;
  in.cy = 248.375;
  in.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  return licd::CameraModel(in);
}

const std::vector<licd::GrayImage>& frames() {
  static const std::vector<licd::GrayImage> sequence = [] {
    const cv::Mat texture = licd::testing::make_texture(kTexture.width, kTexture.height, 2024);
    std::vector<licd::GrayImage> out;
    for (int k = 0; k < kFrames; ++k) {
      const auto H = licd::testing::homography(0.003 * k, 1 + 0.002 * k, 4.0 * k, 2.0 * k, 1e-6 * k,
                                               kImage, kTexture);
      out.push_back(licd::testing::to_gray_image(licd::testing::render(texture, H, kImage)));
    }
    return out;
  }();
  return sequence;
}

// 0, 1, ..., n-1, n-2, ..., 1, 0, 1, ...
std::size_t ping_pong(std::size_t i, std::size_t n) {
  const std::size_t period = 2 * (n - 1);
  const std::size_t k = i % period;
  return k < n ? k : period - k;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void BM_TrackFrame(benchmark::State& state) {
  licd::vision::set_vision_threads(1);
  licd::vision::TrackerOptions options;
  options.max_features = static_cast<int>(state.range(0));
  options.equalize_histogram = state.range(1) != 0;
  licd::vision::KltTracker tracker(euroc_camera(), options);
  licd::FeatureDatabase database;
  const auto& sequence = frames();
  std::size_t i = 0;
  double t = 0;
  std::vector<double> ms, cpu_ms;
  double tracked = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = licd::thread_cpu_ms();  // CPU, not wall: the machine is shared
    const auto result = tracker.track(sequence[ping_pong(i++, sequence.size())], t, database);
    cpu_ms.push_back(licd::thread_cpu_ms() - cpu_start);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count());
    tracked += result.tracked;
    benchmark::DoNotOptimize(result.features.data());
    t += 0.05;
    // The estimator drops measurements older than its window; do the same (11 clones).
    database.remove_measurements_older_than(t - 11 * 0.05);
  }
  state.counters["median_ms"] = percentile(ms, 0.5);
  state.counters["p95_ms"] = percentile(ms, 0.95);
  state.counters["cpu_median_ms"] = percentile(cpu_ms, 0.5);
  state.counters["cpu_p95_ms"] = percentile(cpu_ms, 0.95);
  state.counters["tracked_per_frame"] = tracked / static_cast<double>(ms.size());
}
// Args: features, histogram equalization on/off.
BENCHMARK(BM_TrackFrame)
    ->Args({150, 0})
    ->Args({200, 0})
    ->Args({200, 1})
    ->ArgNames({"features", "equalize"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

// The share of the pyramid (built once per frame, reused for the next frame's tracking).
void BM_BuildPyramid(benchmark::State& state) {
  licd::vision::set_vision_threads(1);
  const auto& image = frames().front();
  const cv::Mat view(image.height, image.width, CV_8UC1,
                     const_cast<std::uint8_t*>(image.pixels->data()),  // read only
                     static_cast<std::size_t>(image.stride));
  std::vector<cv::Mat> pyramid;
  for (auto _ : state) {
    cv::buildOpticalFlowPyramid(view, pyramid, cv::Size(15, 15), 3, true);
    benchmark::DoNotOptimize(pyramid.data());
  }
}
BENCHMARK(BM_BuildPyramid)->Unit(benchmark::kMillisecond);

// Undistortion of 200 pixels (the radtan Newton iterations of CameraModel).
void BM_Undistort200(benchmark::State& state) {
  const auto camera = euroc_camera();
  std::vector<Eigen::Vector2d> pixels;
  for (int i = 0; i < 200; ++i) pixels.emplace_back(10 + (i * 37) % 730, 10 + (i * 53) % 460);
  for (auto _ : state) {
    for (const auto& p : pixels) benchmark::DoNotOptimize(camera.try_undistort(p));
  }
}
BENCHMARK(BM_Undistort200)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
