// GHLD stage and pipeline timings on rendered frames (one thread). `make bench` runs it.
#include "ghld/detector.hpp"
#include "hsv/dehaze.hpp"
#include "hsv/detector.hpp"
#include "horizon/sim.hpp"
#include "horizon/tracker.hpp"
#include "horizon/polar.hpp"

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

using namespace horizon;

namespace {
cv::Mat frame(cv::Size size) {
  const CameraModel cam = CameraModel::from_hfov(size, 73.3);
  SceneParams sc;
  sc.supersample = 1;
  return render_forward(cam, {12, 3}, 40, {0, 0}, sc).bgr;
}
const cv::Size kSizes[] = {{240, 150}, {480, 300}, {480, 480}, {1920, 1200}};

void BM_Segment(benchmark::State& st) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  cv::Mat g;
  cv::cvtColor(frame(s), g, cv::COLOR_BGR2GRAY);
  ghld::SegmentWorkspace ws;
  for (auto _ : st) benchmark::DoNotOptimize(ghld::segment_graph(g, ghld::SegmentParams{}, ws));
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height));
}

// The yardstick for the segmentation stage: OpenCV's Felzenszwalb–Huttenlocher implementation.
void BM_OpenCvGraphSegmentation(benchmark::State& st) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  cv::Mat g;
  cv::cvtColor(frame(s), g, cv::COLOR_BGR2GRAY);
  auto gs = cv::ximgproc::segmentation::createGraphSegmentation(0.5, 300, 100);
  cv::Mat out;
  for (auto _ : st) gs->processImage(g, out);
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height));
}

void BM_Detect(benchmark::State& st, bool paper) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = frame(s);
  ghld::GhldDetector det(paper ? ghld::GhldParams::paper() : ghld::GhldParams::tuned());
  for (auto _ : st) benchmark::DoNotOptimize(det.detect(f));
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height));
}
void BM_Dehaze(benchmark::State& st) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = frame(s);
  hsv::DehazeWorkspace ws;
  for (auto _ : st) benchmark::DoNotOptimize(hsv::dehaze(f, hsv::DehazeParams{}, ws));
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height));
}

void BM_DetectHsv(benchmark::State& st) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = frame(s);
  hsv::HsvDetector det(hsv::HsvParams::tuned());
  for (auto _ : st) benchmark::DoNotOptimize(det.detect(f));
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height));
}
// One tracker update per frame (30 fps), with 0 or 7 gyro samples per frame (200 Hz).
void BM_Tracker(benchmark::State& st, std::string filter, bool gyro) {
  TrackerParams p;
  p.filter = filter;
  Tracker tr(p);
  std::vector<ImuSample> imu;
  if (gyro)
    for (int i = 0; i < 200 * 3600; ++i) imu.push_back({i / 200.0, 0.01, -0.02, 0.005});
  tr.add_imu(imu);
  int frame = 0;
  for (auto _ : st) {
    const double t = frame / 30.0;
    const double roll = 20 * std::sin(t), pitch = 5 * std::cos(0.7 * t);
    benchmark::DoNotOptimize(tr.update(t, Attitude{roll, pitch}));
    ++frame;
  }
}
// A 640×512 division-of-focal-plane mosaic: Stokes analysis and the compensated + uncompensated fit.
void BM_HeadingMosaic640x512(benchmark::State& st) {
  const CameraModel cam = sky_camera_from_hfov({320, 256}, 90);
  const SunPosition sun{140, 35};
  const Attitude att{20, -15};
  const PolarizerImages im = render_polarized_sky(cam, sun, 77, att);
  for (auto _ : st) {
    const StokesImage s = stokes_from_mosaic(im.mosaic);
    benchmark::DoNotOptimize(estimate_heading(s, cam, sun, att));
  }
}
}  // namespace

BENCHMARK(BM_HeadingMosaic640x512)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Tracker, gaussian, std::string("gaussian"), false);
BENCHMARK_CAPTURE(BM_Tracker, kalman, std::string("kalman"), false);
BENCHMARK_CAPTURE(BM_Tracker, kalman_gyro, std::string("kalman"), true)->Iterations(100000);  // within the 1 h log
BENCHMARK(BM_Dehaze)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectHsv)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Segment)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvGraphSegmentation)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, default, false)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, paper, true)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
