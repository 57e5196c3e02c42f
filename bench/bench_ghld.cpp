// GHLD stage and pipeline timings on rendered frames (one thread). `make bench` runs it.
#include "ghld/detector.hpp"
#include "hsv/dehaze.hpp"
#include "hsv/detector.hpp"
#include "horizon/sim.hpp"

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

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
}  // namespace

BENCHMARK(BM_Dehaze)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectHsv)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Segment)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, default, false)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, paper, true)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
