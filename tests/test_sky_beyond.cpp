// Sky beyond a straight line (SkyBeyondParams, Reason::kSkyBeyondLine): under an uncalibrated
// fisheye a thin sky shows in two corners that no straight line joins, and the line through one
// of them is not reported; in a pinhole's frames, rendered and real, no line is refused so.
#include "horizon/eval.hpp"
#include "horizon/ghld.hpp"
#include "horizon/pipeline.hpp"
#include "horizon/sim.hpp"
#include "test_util.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace horizon;
namespace fs = std::filesystem;

namespace {
// `frames` views rendered into `dir` (480×300), evaluated by the default pipeline without a
// camera file (the field of view of the options), the test on or off.
std::vector<FrameEval> eval_uncalibrated(const fs::path& dir, bool pinhole_frames) {
  EvalOptions e;
  e.dataset = dir.string();
  e.pipeline.detector.pinhole_frames = pinhole_frames;
  return evaluate_dataset(e);
}

void render(const fs::path& dir, uint64_t seed, Views views, Lens lens, double hfov_deg) {
  SimOptions o;
  o.frames = 60;
  o.seed = seed;
  o.views = views;
  o.lens = lens;
  o.hfov_deg = hfov_deg;
  o.scene.supersample = 1;
  simulate_dataset(dir.string(), o);
}

int refused_as_beyond(const std::vector<FrameEval>& frames) {
  return int(std::count_if(frames.begin(), frames.end(), [](const FrameEval& f) {
    return f.result.detection.reason_code == Reason::kSkyBeyondLine;
  }));
}
}  // namespace

TEST(SkyBeyond, AnUncalibratedFisheyesThinSkyIsNotReportedThroughOneCorner) {
  test::TempDir dir("sky_beyond_fisheye");
  render(dir.path, 1301, Views::kThinSky, Lens::kFisheye, 140.0);
  int passed[2] = {0, 0}, wrong[2] = {0, 0};
  for (bool on : {false, true}) {
    const auto frames = eval_uncalibrated(dir.path, on);
    for (const FrameEval& f : frames) {
      if (!f.predicted_has) continue;
      passed[on] += f.line_err.pass;
      wrong[on] += !f.line_err.pass;
    }
    if (!on) { EXPECT_EQ(refused_as_beyond(frames), 0) << "the test is off"; }
    for (const FrameEval& f : frames)
      if (f.result.detection.reason_code == Reason::kSkyBeyondLine) {
        EXPECT_TRUE(f.result.detection.candidate) << f.filename << ": the refused line stays the candidate";
        EXPECT_FALSE(f.predicted_has) << f.filename;
      }
  }
  std::printf("reported lines without the test: %d passed, %d wrong; with it: %d passed, %d wrong\n", passed[0],
              wrong[0], passed[1], wrong[1]);
  EXPECT_LE(wrong[1], wrong[0] - 6);
  EXPECT_GE(passed[1], passed[0] - 1);
  // With the camera file and no rectification the same raw frames are known to curve their
  // horizon: Pipeline turns the test off.
  EvalOptions raw;
  raw.dataset = dir.path.string();
  raw.pipeline.camera = CameraModel::from_yaml((dir.path / "camera.yaml").string());
  raw.pipeline.rectify = false;
  EXPECT_EQ(refused_as_beyond(evaluate_dataset(raw)), 0);
}

TEST(SkyBeyond, APinholesLinesAreNotRefused) {
  int refused = 0, frames = 0;
  for (const auto& [seed, views] : {std::pair{1302, Views::kRandom}, std::pair{1303, Views::kThinSky}}) {
    test::TempDir dir("sky_beyond_pinhole");
    render(dir.path, uint64_t(seed), views, Lens::kPinhole, 73.3);
    const auto f = eval_uncalibrated(dir.path, true);
    refused += refused_as_beyond(f);
    frames += int(f.size());
  }
  EXPECT_EQ(refused, 0) << "of " << frames << " rendered pinhole views";
  const auto root = test::shared_dir() / "data" / "horizon-uav-dev";
  if (!fs::exists(root / "label.csv"))
    GTEST_SKIP() << "dataset not found at " << root << " (set HORIZON_SHARED to the shared/ folder)";
  EvalOptions o;
  o.dataset = root.string();
  EXPECT_EQ(refused_as_beyond(evaluate_dataset(o)), 0) << "of the dev set's frames";
}

TEST(SkyBeyond, ParamsOutOfRangeAreRefused) {
  const auto refused = [](void (*set)(ghld::SkyBeyondParams&)) {
    ghld::GhldParams p = ghld::GhldParams::tuned();
    set(p.sky_beyond);
    EXPECT_THROW(ghld::GhldDetector{p}, Error);
  };
  refused([](ghld::SkyBeyondParams& b) { b.min_size_fraction = 0; });
  refused([](ghld::SkyBeyondParams& b) { b.min_distance_fraction = -0.1; });
  refused([](ghld::SkyBeyondParams& b) { b.max_level_step = std::nan(""); });
  refused([](ghld::SkyBeyondParams& b) { b.max_chroma_step = 3; });
  EXPECT_NO_THROW(ghld::GhldDetector{ghld::GhldParams::tuned()});
}
