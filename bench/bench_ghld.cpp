// Stage and pipeline timings (one thread) on rendered frames and on a dev-set frame resized to
// the benchmark sizes, for both methods (ghld: BM_Detect, BM_Stage, BM_Segment; hsv: BM_DetectHsv,
// BM_HsvStage, BM_Dehaze), with OpenCV's GraphSegmentation as the segmentation's yardstick
// (BM_OpenCvGraphSegmentation, and interleaved with ours in BM_SegmentSpeedup). `make bench` runs
// it. Detection benchmarks also report the heap allocations a frame costs in steady state
// (alloc_counter.hpp).
#include "alloc_counter.hpp"
#include "ghld/cascade.hpp"
#include "ghld/confidence.hpp"
#include "ghld/line_extract.hpp"
#include "ghld/segment.hpp"
#include "ghld/sky_beyond.hpp"
#include "ghld/sky_grow.hpp"
#include "horizon/ghld.hpp"
#include "horizon/hsv.hpp"
#include "horizon/pipeline.hpp"
#include "horizon/polar.hpp"
#include "horizon/sim.hpp"
#include "horizon/tracker.hpp"
#include "hsv/edges.hpp"
#include "hsv/segment.hpp"
#include "image/active_area.hpp"
#include "image/dehaze.hpp"
#include "image/glyphs.hpp"
#include "image/processing.hpp"
#include "refine/edge_refine.hpp"
#include "refine/haze_horizon.hpp"

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>

using namespace horizon;

namespace {
const cv::Size kSizes[] = {{240, 150}, {480, 300}, {480, 480}, {1920, 1200}};

// A real frame: the first dev-set image in name order, resized; empty when ../shared is absent.
cv::Mat dev_frame(cv::Size size) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(HORIZON_SHARED_DIR) / "data/horizon-uav-dev/images";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return {};
  std::vector<fs::path> files;
  for (auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  if (files.empty()) return {};
  std::sort(files.begin(), files.end());
  cv::Mat f = cv::imread(files.front().string(), cv::IMREAD_COLOR), out;
  if (f.empty()) return {};
  cv::resize(f, out, size, 0, 0, size.width > f.cols ? cv::INTER_LINEAR : cv::INTER_AREA);
  return out;
}

// `haze`: the rendered view in thick haze (visibility 1200 m), which takes GHLD's dehazed pass.
// `thermal_sea`: the view in the thermal infrared over the sea (a cold sky, sky_darker).
// `trees`: a tree line seen from 2 m up, whose skyline's floor is sought (fit_line_floor).
// `sun`: the sun low in the frame, whose glare clips the sky and the ground beside it.
// `dusk`: dusk in 3 km haze, a view whose glow band's upper edge is the longer boundary at
// 480×300, so that the band's other side is tried and taken (detector.cpp try_other_side).
// `high`: the view from 300 m in 3 km haze, whose line is found deep in the fogged band and moved
// up to the air-light's ridge on the dehazed pass (refine/haze_horizon.cpp ridge_above).
enum class Input { rendered, dev, haze, thermal_sea, trees, sun, dusk, high };

// A rendered frame of the given kind (not `dev`), the same at every size.
cv::Mat frame(cv::Size size, Input input) {
  const CameraModel cam = CameraModel::from_hfov(size, 73.3);
  SceneParams sc;
  sc.supersample = 1;
  if (input == Input::haze) sc.visibility_m = 1200.0;
  if (input == Input::thermal_sea) {
    sc.thermal = true;
    sc.surface = Surface::kSea;
  }
  if (input == Input::trees) {
    sc.skyline = Skyline::kTrees;
    sc.altitude_m = 2;
  }
  sc.sun_in_view = input == Input::sun;
  if (input == Input::high) {
    sc.altitude_m = 300;
    sc.visibility_m = 3000;
  }
  if (input == Input::dusk) {
    sc.dusk = true;
    sc.visibility_m = 3000;
    sc.seed = 503;
    return render_forward(cam, {-53.6, -1.8}, -47.6, {0, 0}, sc).bgr;
  }
  return render_forward(cam, {12, 3}, 40, {0, 0}, sc).bgr;
}

// The benchmark frame at size s: rendered, or the dev frame resized (empty when ../shared is
// absent: the benchmark then reports an error instead of a time).
cv::Mat input_frame(Input input, cv::Size s, benchmark::State& st) {
  cv::Mat f = input == Input::dev ? dev_frame(s) : frame(s, input);
  if (f.empty()) st.SkipWithError("../shared/data/horizon-uav-dev is absent");
  return f;
}

void BM_Segment(benchmark::State& st, Input input) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = input_frame(input, s, st);
  if (f.empty()) return;
  cv::Mat g;
  cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
  ghld::SegmentWorkspace ws;
  for (auto _ : st) benchmark::DoNotOptimize(ghld::segment_graph(g, ghld::SegmentParams{}, ws));
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height));
}

// The yardstick for the segmentation stage: OpenCV's Felzenszwalb–Huttenlocher implementation.
void BM_OpenCvGraphSegmentation(benchmark::State& st, Input input) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = input_frame(input, s, st);
  if (f.empty()) return;
  cv::Mat g;
  cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
  auto gs = cv::ximgproc::segmentation::createGraphSegmentation(0.5, 300, 100);
  cv::Mat out;
  for (auto _ : st) gs->processImage(g, out);
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height));
}

// The goal's ratio measured so that the machine's drift cancels: each iteration runs OpenCV's
// GraphSegmentation once and ours five times, back to back on the same frame, and the counter
// `speedup` is OpenCV's total time over ours (per call). Slow spells of a shared machine slow
// both sides alike here, while two separate benchmarks can land in different spells.
void BM_SegmentSpeedup(benchmark::State& st, Input input) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = input_frame(input, s, st);
  if (f.empty()) return;
  cv::Mat g, out;
  cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
  ghld::SegmentWorkspace ws;
  auto gs = cv::ximgproc::segmentation::createGraphSegmentation(0.5, 300, 100);
  using Clock = std::chrono::steady_clock;
  constexpr int kOursPerIteration = 5;
  double opencv_s = 0, ours_s = 0;
  for (auto _ : st) {
    const auto t0 = Clock::now();
    gs->processImage(g, out);
    const auto t1 = Clock::now();
    for (int i = 0; i < kOursPerIteration; ++i)
      benchmark::DoNotOptimize(ghld::segment_graph(g, ghld::SegmentParams{}, ws));
    const auto t2 = Clock::now();
    opencv_s += std::chrono::duration<double>(t1 - t0).count();
    ours_s += std::chrono::duration<double>(t2 - t1).count() / kOursPerIteration;
  }
  const double n = double(st.iterations());
  st.counters["opencv_ms"] = 1e3 * opencv_s / n;
  st.counters["ours_ms"] = 1e3 * ours_s / n;
  st.counters["speedup"] = opencv_s / ours_s;
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height));
}

// Heap allocations per call of f in steady state (after warm-up), counted outside the timing.
template <class F>
double allocations_per_call(F&& f) {
  for (int i = 0; i < 3; ++i) f();
  const uint64_t a0 = bench::allocation_count();
  for (int i = 0; i < 10; ++i) f();
  return double(bench::allocation_count() - a0) / 10.0;
}

// `one_side`: the default without the sky band's other side (LineParams::second_part_fraction 0).
enum class Path { fine, full_resolution, paper, one_side };

void BM_Detect(benchmark::State& st, Path path, Input input) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = input_frame(input, s, st);
  if (f.empty()) return;
  ghld::GhldParams params = path == Path::paper ? ghld::GhldParams::paper() : ghld::GhldParams::tuned();
  if (path == Path::full_resolution) params.process_max_side = 0;  // segment the input as it is
  if (path == Path::one_side) params.line.second_part_fraction = 0;
  ghld::GhldDetector det(params);
  // The steady-state interface: one Detection reused frame after frame (detector.hpp).
  Detection out;
  st.counters["allocs_per_frame"] = allocations_per_call([&] { det.detect_into(f, nullptr, out); });
  for (auto _ : st) {
    det.detect_into(f, nullptr, out);
    benchmark::DoNotOptimize(out.line);
  }
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height) +
              (out.evidence.haze_placed ? " placed in haze" : "") + (out.sky_darker ? " sky darker" : ""));
}

// The default pipeline's stages one by one, on the rendered or the dev frame at the benchmark
// size: colour conversion, the downscale to the 160 px processing size, the glyph filter (on a
// frame without an overlay: the search, and a fill where it finds strokes), segmentation (III-B),
// cascade filter (III-C), sky growing, line extraction (III-D), the edge refinement on the
// input frame, the search for sky beyond the line, the haze model's place (haze_place, on a hazy
// frame) and the confidence.
void BM_Stage(benchmark::State& st, std::string stage, Input input) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = input_frame(input, s, st);
  if (f.empty()) return;
  const ghld::GhldParams p = ghld::GhldParams::tuned();
  cv::Mat gray, small;
  DownscaleScratch scratch;
  cv::cvtColor(f, gray, cv::COLOR_BGR2GRAY);
  const cv::Mat& work = to_processing_size(gray, p.process_max_side, small, scratch);
  ghld::SegmentWorkspace sws;
  const ghld::Segmentation seg = ghld::segment_graph(work, p.segment, sws);
  ghld::CascadeWorkspace cws;
  ghld::CascadeResult cas;
  ghld::cascade_filter(seg, work, p.cascade, cws, cas);
  ghld::SkyGrowWorkspace gws;
  cv::Mat mask;
  ghld::grow_sky(seg, work, cas, p.grow, gws, mask);
  ghld::LineWorkspace lws;
  ghld::LineResult lr;
  ghld::extract_horizon_line(mask, p.line, lws, nullptr, lr);
  const ProcessingScale scale(s, work.size());
  const Line line_in = scale.line_to_input(lr.line);
  std::vector<cv::Point2d> boundary_in;
  for (auto& q : lr.boundary) boundary_in.push_back(scale.to_input(q));
  refine::EdgeRefineWorkspace ews;
  refine::EdgeRefineResult er;
  refine::refine_on_edges(gray, line_in, boundary_in, p.edges, ews, er);  // the line haze_place starts from
  refine::HazeHorizonWorkspace hws;
  GlyphWorkspace gly_ws;
  cv::Mat filled;
  // Each stage as the detector calls it, into reused buffers.
  std::function<void()> once;
  if (stage == "active_area")  // the pipeline's bar search, before the detector (a frame without bars)
    once = [&] { benchmark::DoNotOptimize(find_active_area(f)); };
  else if (stage == "cvt_gray")
    once = [&] { cv::cvtColor(f, gray, cv::COLOR_BGR2GRAY); };
  else if (stage == "downscale")
    once = [&] { to_processing_size(gray, p.process_max_side, small, scratch); };
  else if (stage == "glyphs")  // an overlay's glyphs found and filled in (the frame has none drawn)
    once = [&] {
      const int window = glyph_window_px(p.glyphs.window_fraction, work.size());
      if (find_glyphs(work, window, p.glyphs.min_contrast, gly_ws) > 0) fill_glyphs(work, window, gly_ws, filled);
    };
  else if (stage == "segment")
    once = [&] { ghld::segment_graph(work, p.segment, sws); };
  else if (stage == "cascade")
    once = [&] { ghld::cascade_filter(seg, work, p.cascade, cws, cas); };
  else if (stage == "grow")
    once = [&] { ghld::grow_sky(seg, work, cas, p.grow, gws, mask); };
  else if (stage == "line")
    once = [&] { ghld::extract_horizon_line(mask, p.line, lws, nullptr, lr); };
  else if (stage == "edge_refine")
    once = [&] { refine::refine_on_edges(gray, line_in, boundary_in, p.edges, ews, er); };
  else if (stage == "sky_beyond")  // the search for sky beyond the line (the frame has none)
    once = [&] {
      benchmark::DoNotOptimize(ghld::find_sky_beyond(seg, cas, work, mask, lr.line, f, scale, p.sky_beyond));
    };
  else if (stage == "haze_place")  // the haze model's place, then the knee with the angle
    once = [&] {
      Line l = er.found ? er.line : line_in;
      benchmark::DoNotOptimize(refine::place_in_haze(gray, l, p.haze, hws));
    };
  else if (stage == "haze_place_ridge")  // as the dehazed pass calls it: the ridge first
    once = [&] {
      Line l = er.found ? er.line : line_in;
      benchmark::DoNotOptimize(refine::place_in_haze(gray, l, p.haze, hws, true));
    };
  else if (stage == "confidence")  // the evidence behind the line and the calibrated model
    once = [&] {
      LineEvidence ev;
      ev.smoothness = ghld::smoothness_factor(work, mask);
      ghld::measure_line_geometry(line_in, boundary_in, s, ev);
      benchmark::DoNotOptimize(ghld::confidence_from_evidence(ev, p.confidence));
    };
  st.counters["allocs_per_call"] = allocations_per_call(once);
  for (auto _ : st) {
    once();
    benchmark::ClobberMemory();
  }
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height) + " (processing " + std::to_string(work.cols) +
              "x" + std::to_string(work.rows) + ")");
}
// The pipeline's active area on a frame with bars: the search, and the check that keeps a found
// area for the next frames of a video. The benchmark size is the sensor's image, pillarboxed with
// black bars of a tenth of its width on each side.
void BM_ActiveArea(benchmark::State& st, bool check) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = input_frame(Input::rendered, s, st);
  if (f.empty()) return;
  const int bar = std::max(2, s.width / 10);
  cv::Mat frame;
  cv::copyMakeBorder(f, frame, 0, 0, bar, bar, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  const cv::Rect area = find_active_area(frame);
  if (!active_area_holds(frame, area)) st.SkipWithError("the found area does not hold");
  for (auto _ : st) {
    if (check)
      benchmark::DoNotOptimize(active_area_holds(frame, area));
    else
      benchmark::DoNotOptimize(find_active_area(frame));
  }
  st.SetLabel(std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + " (bars " + std::to_string(bar) + " px)");
}
// The whole Pipeline (active area, detection, attitude) on a rendered frame, with a pinhole
// camera or with a lens model, whose frames are remapped to an ideal pinhole first. `rim`: nose
// down, so that the only sky lies at the fisheye's rim past the rectified view, which finds no
// horizon; the raw frame is then searched whole.
void BM_PipelineLens(benchmark::State& st, Lens lens, bool rim) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const CameraModel cam = simulated_camera(s, lens == Lens::kFisheye ? 150.0 : 73.3, lens);
  SceneParams sc;
  sc.seed = 5;
  const cv::Mat frame = render_forward(cam, rim ? Attitude{25, -64} : Attitude{12, 3}, 0, {0, 0}, sc).bgr;
  PipelineOptions o;
  o.camera = cam;
  Pipeline pipe(o);
  FrameResult r;
  pipe.process_into(frame, nullptr, r);
  if (!r.has_attitude) st.SkipWithError(("no horizon: " + r.detection.reason).c_str());
  for (auto _ : st) {
    pipe.process_into(frame, nullptr, r);
    benchmark::DoNotOptimize(r.attitude);
  }
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height) + " " + lens_name(lens) +
              (rim ? " rim sky" : ""));
}
void BM_Dehaze(benchmark::State& st, Input input) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = input_frame(input, s, st);
  if (f.empty()) return;
  hsv::DehazeWorkspace ws;
  for (auto _ : st) benchmark::DoNotOptimize(hsv::dehaze(f, hsv::DehazeParams{}, ws));
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height));
}

void BM_DetectHsv(benchmark::State& st, Input input) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = input_frame(input, s, st);
  if (f.empty()) return;
  hsv::HsvDetector det(hsv::HsvParams::tuned());
  for (auto _ : st) benchmark::DoNotOptimize(det.detect(f));
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height));
}

// The second paper's stages one by one (hsv default): the downscale to its 240 px processing
// size, the HSV dynamic-threshold sky mask (2.2), the adaptive bilateral Canny on the mask and
// PPHT with the pick of the horizon among its segments (2.3). The edge refinement after them is
// the same stage as GHLD's (BM_Stage/edge_refine).
void BM_HsvStage(benchmark::State& st, std::string stage, Input input) {
  cv::setNumThreads(1);
  const cv::Size s = kSizes[st.range(0)];
  const cv::Mat f = input_frame(input, s, st);
  if (f.empty()) return;
  const hsv::HsvParams p = hsv::HsvParams::tuned();
  cv::Mat small;
  const cv::Mat work = to_processing_size(f, p.process_max_side, small).clone();
  hsv::HsvWorkspace ws;
  const cv::Mat mask = hsv::segment_hsv(work, p.segment, ws).clone();
  const hsv::CannyResult edges = hsv::adaptive_bilateral_canny(mask, p.canny);
  std::function<void()> once;
  if (stage == "downscale")
    once = [&] { benchmark::DoNotOptimize(to_processing_size(f, p.process_max_side, small)); };
  else if (stage == "segment")
    once = [&] { benchmark::DoNotOptimize(hsv::segment_hsv(work, p.segment, ws)); };
  else if (stage == "canny")
    once = [&] { benchmark::DoNotOptimize(hsv::adaptive_bilateral_canny(mask, p.canny)); };
  else if (stage == "hough")
    once = [&] { benchmark::DoNotOptimize(hsv::pick_horizon_segments(edges.edges, mask, p.hough)); };
  for (auto _ : st) {
    once();
    benchmark::ClobberMemory();
  }
  st.SetLabel(std::to_string(s.width) + "x" + std::to_string(s.height) + " (processing " + std::to_string(work.cols) +
              "x" + std::to_string(work.rows) + ")");
}
// One tracker update per frame (30 fps), with 0 or 7 gyro samples per frame (200 Hz).
void BM_Tracker(benchmark::State& st, Filter filter, bool gyro, NoiseModel noise) {
  TrackerParams p;
  p.filter = filter;
  p.kalman.noise = noise;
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
// A 640×512 division-of-focal-plane mosaic: Stokes analysis and the compensated + uncompensated
// fit, by `method` (the sun vector on every `step`-th row and column).
void BM_HeadingMosaic640x512(benchmark::State& st, HeadingMethod method, int step) {
  const CameraModel cam = sky_camera_from_hfov({320, 256}, 90);
  const SunPosition sun{140, 35};
  const Attitude att{20, -15};
  const PolarizerImages im = render_polarized_sky(cam, sun, 77, att);
  HeadingParams hp;
  hp.method = method;
  hp.pixel_step = step;
  for (auto _ : st) {
    const StokesImage s = stokes_from_mosaic(im.mosaic);
    benchmark::DoNotOptimize(estimate_heading(s, cam, sun, att, hp));
  }
}
// The Stokes analysis alone.
void BM_StokesMosaic640x512(benchmark::State& st) {
  const CameraModel cam = sky_camera_from_hfov({320, 256}, 90);
  const PolarizerImages im = render_polarized_sky(cam, {140, 35}, 77, {20, -15});
  for (auto _ : st) benchmark::DoNotOptimize(stokes_from_mosaic(im.mosaic));
}
}  // namespace

BENCHMARK_CAPTURE(BM_HeadingMosaic640x512, sun_vector, HeadingMethod::kSunVector, 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HeadingMosaic640x512, sun_vector_step2, HeadingMethod::kSunVector, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HeadingMosaic640x512, scan, HeadingMethod::kScan, 1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StokesMosaic640x512)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Tracker, gaussian, Filter::kGaussian, false, NoiseModel::kAdaptive);
BENCHMARK_CAPTURE(BM_Tracker, kalman, Filter::kKalman, false, NoiseModel::kAdaptive);
BENCHMARK_CAPTURE(BM_Tracker, kalman_fixed_noise, Filter::kKalman, false, NoiseModel::kFixed);
BENCHMARK_CAPTURE(BM_Tracker, kalman_gyro, Filter::kKalman, true, NoiseModel::kAdaptive)
    ->Iterations(100000);  // within the 1 h log
BENCHMARK_CAPTURE(BM_Dehaze, rendered, Input::rendered)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Dehaze, dev, Input::dev)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DetectHsv, rendered, Input::rendered)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DetectHsv, dev, Input::dev)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Segment, rendered, Input::rendered)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Segment, dev, Input::dev)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvGraphSegmentation, rendered, Input::rendered)
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvGraphSegmentation, dev, Input::dev)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SegmentSpeedup, rendered, Input::rendered)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SegmentSpeedup, dev, Input::dev)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, default, Path::fine, Input::rendered)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, default_dev, Path::fine, Input::dev)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, default_haze, Path::fine, Input::haze)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, default_thermal_sea, Path::fine, Input::thermal_sea)
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, default_trees, Path::fine, Input::trees)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, default_sun, Path::fine, Input::sun)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, default_high, Path::fine, Input::high)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, default_dusk, Path::fine, Input::dusk)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, one_side_dusk, Path::one_side, Input::dusk)
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, full_resolution, Path::full_resolution, Input::rendered)
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, paper, Path::paper, Input::rendered)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, paper_dev, Path::paper, Input::dev)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
// Stage benchmarks: <stage> on the rendered frame, <stage>_dev on the dev frame.
#define HORIZON_STAGE(fn, name)                                                                                      \
  BENCHMARK_CAPTURE(fn, name, std::string(#name), Input::rendered)->DenseRange(0, 3)->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(fn, name##_dev, std::string(#name), Input::dev)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)
HORIZON_STAGE(BM_Stage, active_area);
HORIZON_STAGE(BM_Stage, cvt_gray);
HORIZON_STAGE(BM_Stage, downscale);
HORIZON_STAGE(BM_Stage, glyphs);
HORIZON_STAGE(BM_Stage, segment);
HORIZON_STAGE(BM_Stage, cascade);
HORIZON_STAGE(BM_Stage, grow);
HORIZON_STAGE(BM_Stage, line);
HORIZON_STAGE(BM_Stage, edge_refine);
HORIZON_STAGE(BM_Stage, sky_beyond);
BENCHMARK_CAPTURE(BM_Stage, edge_refine_trees, std::string("edge_refine"), Input::trees)
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Stage, edge_refine_sun, std::string("edge_refine"), Input::sun)
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond);
HORIZON_STAGE(BM_Stage, confidence);
BENCHMARK_CAPTURE(BM_Stage, haze_place_high, std::string("haze_place_ridge"), Input::high)
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Stage, haze_place_haze, std::string("haze_place"), Input::haze)
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ActiveArea, search, false)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ActiveArea, check, true)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineLens, pinhole, Lens::kPinhole, false)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineLens, wide, Lens::kWide, false)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineLens, fisheye, Lens::kFisheye, false)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineLens, fisheye_rim, Lens::kFisheye, true)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);
HORIZON_STAGE(BM_HsvStage, downscale);
HORIZON_STAGE(BM_HsvStage, segment);
HORIZON_STAGE(BM_HsvStage, canny);
HORIZON_STAGE(BM_HsvStage, hough);
BENCHMARK_MAIN();
