// End to end on rendered frames with exact truth: roll within ±60°, pitch within ±18°.
#include "horizon/eval.hpp"
#include "horizon/ghld.hpp"
#include "horizon/pipeline.hpp"
#include "horizon/sim.hpp"
#include "test_util.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <random>

using namespace horizon;

namespace {
struct SimRun {
  AttitudeErrorStats pinhole, paper;
  int missed = 0;
};
// altitude_known: the pipeline is told the scene's altitude (the dip correction).
SimRun run_frames(const CameraModel& render_cam, const CameraModel& detect_cam, int frames, uint64_t seed,
                  SceneParams scene, bool altitude_known = true) {
  PipelineOptions o;
  o.camera = detect_cam;
  if (altitude_known) o.altitude_m = scene.altitude_m;
  Pipeline pipe(o);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<AttitudeSample> pin, pap;
  SimRun r;
  for (int i = 0; i < frames; ++i) {
    const Attitude truth{60 * u(rng), 18 * u(rng)};
    scene.seed = seed * 100 + uint64_t(i);
    const RenderedFrame fr = render_forward(render_cam, truth, 180 * u(rng), {1000 * u(rng), 1000 * u(rng)}, scene);
    const FrameResult res = pipe.process(fr.bgr);
    if (!res.has_attitude) {
      ++r.missed;
      continue;
    }
    pin.push_back({res.attitude_pinhole, truth});
    pap.push_back({res.attitude_paper, truth});
  }
  r.pinhole = attitude_error_stats(pin);
  r.paper = attitude_error_stats(pap);
  return r;
}
}  // namespace

TEST(PipelineSim, RollWithinHalfADegreeOnHazyCloudyNoisyFrames) {
  const CameraModel cam = test::test_camera();
  const SimRun r = run_frames(cam, cam, 24, 11, SceneParams{});
  EXPECT_EQ(r.missed, 0);
  EXPECT_LE(r.pinhole.roll_rmse, 0.5);
  // Aerial haze lowers the visible edge a little: pitch reads high, but by well under a degree.
  EXPECT_LE(r.pinhole.pitch_rmse, 1.0);
  EXPECT_GT(r.pinhole.pitch_bias, 0.0);
  // The paper's sky-fraction model is worse in pitch once the aircraft rolls (Fig. 8).
  EXPECT_GT(r.paper.pitch_rmse, r.pinhole.pitch_rmse);
}

// The sun low in the frame: its glare lifts the ground beside it toward the sky's level and
// saturates both near the disc, and its ghosts lie over the ground.
TEST(PipelineSim, TheSunsGlareLeavesRollAndPitchInPlace) {
  const CameraModel cam = test::test_camera();
  SceneParams sunny;
  sunny.sun_in_view = true;
  const SimRun r = run_frames(cam, cam, 24, 13, sunny);
  EXPECT_LE(r.missed, 1);
  EXPECT_LE(r.pinhole.roll_rmse, 0.6) << "roll RMSE";
  EXPECT_LE(r.pinhole.pitch_rmse, 1.0) << "pitch RMSE";
}

TEST(PipelineSim, NoHazeNoBias) {
  const CameraModel cam = test::test_camera();
  SceneParams clear;
  clear.visibility_m = 0;
  const SimRun r = run_frames(cam, cam, 12, 5, clear);
  EXPECT_EQ(r.missed, 0);
  EXPECT_LE(r.pinhole.roll_rmse, 0.3);
  // A sharp edge's departure crossing lies half a pixel on the sky side; the footprint offset of
  // the edge refinement takes it back (without it the bias here is about −0.1°, 0.55 px).
  EXPECT_LE(std::fabs(r.pinhole.pitch_bias), 0.04) << "pitch bias " << r.pinhole.pitch_bias;
  EXPECT_LE(r.pinhole.pitch_rmse, 0.06) << "pitch RMSE " << r.pinhole.pitch_rmse;
}

// Over a spherical Earth the visible horizon lies the dip below the horizontal: the pitch from
// the line reads high by it unless the altitude is given.
TEST(PipelineSim, TheDipIsCorrectedWhenTheAltitudeIsKnown) {
  const CameraModel cam = test::test_camera();
  for (double altitude_m : {1000.0, 3000.0}) {
    SceneParams clear;
    clear.visibility_m = 0;
    clear.altitude_m = altitude_m;
    const double dip = horizon_dip_deg(altitude_m);
    const SimRun blind = run_frames(cam, cam, 10, 7, clear, false);
    const SimRun told = run_frames(cam, cam, 10, 7, clear, true);
    ASSERT_EQ(told.missed, 0);
    EXPECT_NEAR(blind.pinhole.pitch_bias, dip, 0.2) << altitude_m << " m";
    EXPECT_LE(std::fabs(told.pinhole.pitch_bias), 0.05) << altitude_m << " m, dip " << dip;
    EXPECT_LE(told.pinhole.roll_rmse, 0.3);
  }
}

// A 150° fisheye and a strong barrel lens: detection runs on the frame remapped to a pinhole, so
// a horizon curving towards a corner is fitted straight; the line's curve is given in the frame.
TEST(PipelineSim, FisheyeAndWideLensesAreRectifiedBeforeDetection) {
  for (Lens lens : {Lens::kFisheye, Lens::kWide}) {
    const CameraModel cam = simulated_camera({480, 300}, lens == Lens::kFisheye ? 150 : 90, lens);
    SceneParams clear;
    clear.visibility_m = 0;
    const SimRun r = run_frames(cam, cam, 12, 9, clear);
    EXPECT_LE(r.missed, 1) << lens_name(lens);
    EXPECT_LE(r.pinhole.roll_rmse, 0.3) << lens_name(lens);
    EXPECT_LE(r.pinhole.roll_max, 1.0) << lens_name(lens);
    EXPECT_LE(std::fabs(r.pinhole.pitch_bias), 0.3) << lens_name(lens);
  }
  // The curve: from border to border, on the rendered sky mask's edge.
  const CameraModel cam = simulated_camera({480, 300}, 150, Lens::kFisheye);
  SceneParams clear = test::clean_scene();
  const RenderedFrame fr = render_forward(cam, {20, -5}, 0, {0, 0}, clear);
  PipelineOptions o;
  o.camera = cam;
  Pipeline pipe(o);
  const FrameResult res = pipe.process(fr.bgr);
  ASSERT_TRUE(res.has_attitude) << res.detection.reason;
  ASSERT_GE(res.horizon_px.size(), 10u);
  cv::Mat edge;
  cv::Mat dist_to_edge;
  cv::Canny(fr.sky_mask, edge, 50, 150);
  cv::distanceTransform(~edge, dist_to_edge, cv::DIST_L2, 3);
  for (const auto& p : res.horizon_px) {
    const cv::Point q(std::clamp(int(std::lround(p.x)), 0, 479), std::clamp(int(std::lround(p.y)), 0, 299));
    EXPECT_LT(dist_to_edge.at<float>(q), 3.0f) << p;
  }
  // It runs the whole horizon in view, past the rectified view's ±60° to the frame's sides, as the
  // mask's edge does: the chord compares with a label drawn on the frame.
  EXPECT_LT(std::min(res.horizon_px.front().x, res.horizon_px.back().x), 4.0);
  EXPECT_GT(std::max(res.horizon_px.front().x, res.horizon_px.back().x), 475.0);
}

namespace {
// A rendered set through a lens, without supersampling (the tests' renders stay quick).
SimOptions lens_set(Lens lens, double hfov_deg, Views views, uint64_t seed, int frames) {
  SimOptions o;
  o.frames = frames;
  o.seed = seed;
  o.views = views;
  o.lens = lens;
  o.hfov_deg = hfov_deg;
  o.scene.supersample = 1;
  return o;
}
}  // namespace

// A wide lens recorded with bars (a 4:3 sensor in a 16:9 stream): the bars are found in the raw
// frame, where their edges are straight, and only the sensor's image is rectified. The lines are
// those of the frame's labels, thin skies along the curved top of the image included.
TEST(PipelineSim, BarsAroundADistortedImageAreFoundBeforeItIsRectified) {
  test::TempDir dir("wide_bars");
  SimOptions o = lens_set(Lens::kWide, 95, Views::kThinSky, 31, 8);
  o.letterbox = true;
  const auto rows = simulate_dataset(dir.path.string(), o);
  PipelineOptions po;
  po.camera = CameraModel::from_yaml((dir.path / "camera.yaml").string());
  const cv::Rect sensor(int(std::lround(po.camera->cx - 239.5)), int(std::lround(po.camera->cy - 149.5)), 480, 300);
  Pipeline pipe(po);
  const auto labels = read_labels((dir.path / "label.csv").string());
  int passed = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const cv::Mat img = cv::imread((dir.path / "images" / rows[i].filename).string());
    const FrameResult r = pipe.process(img);
    EXPECT_EQ(r.detection.active_area_px, sensor) << rows[i].filename;
    passed += r.has_attitude && line_errors(r.detection.line, labels[i].line(img.size()), img.size()).pass;
  }
  EXPECT_GE(passed, int(rows.size()) - 1);
}

// A thin sky at a 140° fisheye's rim, past the rectified view's ±60°: the view finds nothing, and
// the raw frame, searched whole, finds it. With rectification off every frame is detected raw, and
// the line is the curve of the plane its boundary's rays span, so the chord is the label's. With
// bars, the curve is the sensor image's, in the frame's pixels.
TEST(PipelineSim, AThinSkyAtAFisheyesRimIsFoundOnTheWholeFrame) {
  for (bool bars : {false, true}) {
    test::TempDir dir(bars ? "fisheye_rim_bars" : "fisheye_rim");
    SimOptions o = lens_set(Lens::kFisheye, 140, Views::kThinSky, 1081, 30);
    o.letterbox = bars;
    const auto rows = simulate_dataset(dir.path.string(), o);
    const auto labels = read_labels((dir.path / "label.csv").string());
    for (bool rectify : {true, false}) {
      PipelineOptions po;
      po.camera = CameraModel::from_yaml((dir.path / "camera.yaml").string());
      po.rectify = rectify;
      Pipeline pipe(po);
      int passed = 0, reported = 0, roll_within_1deg = 0;
      for (size_t i = 0; i < rows.size(); ++i) {
        const cv::Mat img = cv::imread((dir.path / "images" / rows[i].filename).string());
        const FrameResult r = pipe.process(img);
        if (!r.has_attitude) continue;
        ++reported;
        passed += line_errors(r.detection.line, labels[i].line(img.size()), img.size()).pass;
        roll_within_1deg += std::fabs(wrap_deg_180(r.attitude.roll_deg - rows[i].attitude.roll_deg)) < 1.0;
      }
      EXPECT_GE(passed, 22) << "bars " << bars << ", rectify " << rectify;
      EXPECT_LE(reported - passed, 2) << "bars " << bars << ", rectify " << rectify;
      EXPECT_GE(roll_within_1deg, passed - 1) << "bars " << bars << ", rectify " << rectify;
    }
  }
}

// The line in raw pixels is the curve's chord, and its positive side is the sky's even where the
// curve bows far from its chord: above and below the centre, under both lenses.
TEST(PipelineSim, TheRawChordKeepsTheSkyOnItsPositiveSide) {
  for (Lens lens : {Lens::kFisheye, Lens::kWide}) {
    const CameraModel cam = simulated_camera({480, 300}, lens == Lens::kFisheye ? 150 : 100, lens);
    PipelineOptions o;
    o.camera = cam;
    Pipeline pipe(o);
    for (double pitch : {-12.0, -6.0, 6.0, 12.0}) {
      const RenderedFrame fr = render_forward(cam, {5, pitch}, 0, {0, 0}, test::clean_scene());
      const FrameResult res = pipe.process(fr.bgr);
      ASSERT_TRUE(res.has_attitude) << lens_name(lens) << " pitch " << pitch << ": " << res.detection.reason;
      long long sky_side = 0, ground_side = 0;
      for (int y = 0; y < fr.sky_mask.rows; ++y)
        for (int x = 0; x < fr.sky_mask.cols; ++x)
          if (fr.sky_mask.at<uint8_t>(y, x))
            ++(res.detection.line.signed_distance({double(x), double(y)}) > 0 ? sky_side : ground_side);
      EXPECT_GT(sky_side, 20 * ground_side) << lens_name(lens) << " pitch " << pitch;
    }
  }
}

TEST(PipelineSim, LensDistortionIsRemovedBeforeTheFit) {
  CameraModel cam = test::test_camera({480, 300}, 90);
  cam.dist = {-0.22, 0.05, 0, 0, 0};
  CameraModel ignorant = cam;
  ignorant.dist = {0, 0, 0, 0, 0};
  SceneParams clear;
  clear.visibility_m = 0;
  const SimRun with = run_frames(cam, cam, 12, 9, clear);
  const SimRun without = run_frames(cam, ignorant, 12, 9, clear);
  EXPECT_EQ(with.missed, 0);
  EXPECT_LE(with.pinhole.roll_rmse, 0.5);
  EXPECT_LE(with.pinhole.pitch_rmse, 0.5);
  EXPECT_GT(without.pinhole.pitch_rmse + without.pinhole.roll_rmse, with.pinhole.pitch_rmse + with.pinhole.roll_rmse);
}

// FrameResult::roll_sigma_deg on rendered frames of clear air: the detector's own 1σ holds the
// roll error about as a 1σ should, and a tree line's skyline is less certain than a plain one.
TEST(PipelineSim, TheDetectorsSigmaHoldsTheRollError) {
  const CameraModel cam = test::test_camera();
  auto run = [&](Skyline skyline, std::vector<double>& sigmas) {
    SceneParams scene;
    scene.visibility_m = 0;
    scene.skyline = skyline;
    if (skyline != Skyline::kNone) scene.altitude_m = 2;  // clutter hides the horizon from low down
    PipelineOptions o;
    o.camera = cam;
    o.altitude_m = scene.altitude_m;
    Pipeline pipe(o);
    std::mt19937_64 rng(41);
    std::uniform_real_distribution<double> u(-1, 1);
    int within_2sigma = 0, n = 0;
    for (int i = 0; i < 30; ++i) {
      const Attitude truth{40 * u(rng), 10 * u(rng)};
      scene.seed = 4100 + uint64_t(i);
      const FrameResult r = pipe.process(render_forward(cam, truth, 180 * u(rng), {0, 0}, scene).bgr);
      if (!r.has_attitude) continue;
      EXPECT_TRUE(r.has_sigma) << "frame " << i;
      if (!r.has_sigma) continue;
      EXPECT_GT(r.roll_sigma_deg, 0);
      EXPECT_GT(r.pitch_sigma_deg, 0);
      sigmas.push_back(r.roll_sigma_deg);
      within_2sigma += std::fabs(r.attitude.roll_deg - truth.roll_deg) <= 2 * r.roll_sigma_deg;
      ++n;
    }
    return n > 0 ? double(within_2sigma) / n : 0.0;
  };
  std::vector<double> plain, trees;
  EXPECT_GE(run(Skyline::kNone, plain), 0.8);
  run(Skyline::kTrees, trees);
  ASSERT_GE(plain.size(), 20u);
  ASSERT_GE(trees.size(), 20u);
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  EXPECT_GT(median(trees), 3 * median(plain));
}

// Clutter hides sky above the horizon, never below: on tree lines and buildings seen from 2 m up
// the line lies on the skyline's floor, nearer the true horizon than the skyline's middle
// (EdgeRefineParams::floor_quantile = 0; a forest without a gap hides the horizon all along),
// and on a plain horizon it stays where it was.
TEST(PipelineSim, TheLineLiesOnTheSkylinesFloor) {
  const CameraModel cam = test::test_camera();
  ghld::GhldParams off = ghld::GhldParams::tuned();
  off.edges.floor_quantile = 0;
  ghld::GhldDetector with_floor(ghld::GhldParams::tuned()), without(off);
  // The mean signed distance of the line from the true horizon at the image's centre column
  // (positive: in the true sky), over the frames where both find a line.
  auto offsets = [&](Skyline skyline, double& floor_px, double& middle_px) {
    SceneParams scene;
    scene.visibility_m = 0;
    scene.skyline = skyline;
    if (skyline != Skyline::kNone) scene.altitude_m = 2;
    std::mt19937_64 rng(43);
    std::uniform_real_distribution<double> u(-1, 1);
    int n = 0;
    floor_px = middle_px = 0;
    for (int i = 0; i < 20; ++i) {
      scene.seed = 4300 + uint64_t(i);
      const RenderedFrame fr = render_forward(cam, {30 * u(rng), 8 * u(rng)}, 180 * u(rng), {0, 0}, scene);
      const Detection a = with_floor.detect(fr.bgr), b = without.detect(fr.bgr);
      if (!fr.has_horizon || !a.line.valid() || !b.line.valid()) continue;
      const double x = cam.size.width / 2.0;
      auto at_centre = [&](const Line& l) { return fr.horizon.signed_distance({x, -(l.a * x + l.c) / l.b}); };
      floor_px += at_centre(a.line), middle_px += at_centre(b.line), ++n;
    }
    ASSERT_GE(n, 15) << skyline_name(skyline);
    floor_px /= n, middle_px /= n;
  };
  for (Skyline k : {Skyline::kTrees, Skyline::kBuildings}) {
    double f = 0, m = 0;
    offsets(k, f, m);
    EXPECT_GT(m, 3.0) << skyline_name(k);
    EXPECT_LT(std::fabs(f), 0.7 * m) << skyline_name(k) << " floor " << f << " middle " << m;
  }
  double f = 0, m = 0;
  offsets(Skyline::kNone, f, m);
  EXPECT_LT(std::fabs(f - m), 0.3) << "floor " << f << " middle " << m;
}

// Tree lines seen from 2 m up, with clearings: roll follows the horizon where it shows between
// the trees (EdgeRefineParams::floor_max_tilt), where the skyline's general direction is tilted
// by the trees on one side of a clearing.
TEST(PipelineSim, RollFollowsTheHorizonWhereItShowsBetweenTheTrees) {
  const CameraModel cam = test::test_camera();
  ghld::GhldParams parallel = ghld::GhldParams::tuned();
  parallel.edges.floor_max_tilt = 0;
  ghld::GhldDetector turned(ghld::GhldParams::tuned()), kept(parallel);
  SceneParams scene;
  scene.visibility_m = 0;
  scene.skyline = Skyline::kTrees;
  scene.altitude_m = 2;
  std::mt19937_64 rng(47);
  std::uniform_real_distribution<double> u(-1, 1);
  double se_turned = 0, se_kept = 0;
  int n = 0;
  for (int i = 0; i < 40; ++i) {
    const Attitude truth{40 * u(rng), 10 * u(rng)};
    scene.seed = 4700 + uint64_t(i);
    const RenderedFrame fr = render_forward(cam, truth, 180 * u(rng), {0, 0}, scene);
    const Detection a = turned.detect(fr.bgr), b = kept.detect(fr.bgr);
    if (!fr.has_horizon || !a.line.valid() || !b.line.valid()) continue;
    auto err = [&](const Line& l) {
      return std::remainder(attitude_from_line(l, cam).roll_deg - truth.roll_deg, 360.0);
    };
    se_turned += err(a.line) * err(a.line), se_kept += err(b.line) * err(b.line), ++n;
  }
  ASSERT_GE(n, 30);
  const double rmse_turned = std::sqrt(se_turned / n), rmse_kept = std::sqrt(se_kept / n);
  EXPECT_LT(rmse_turned, 1.0) << "kept direction " << rmse_kept;
  EXPECT_LT(rmse_turned, 0.9 * rmse_kept) << "turned " << rmse_turned;
}
