// The horizon placed inside aerial haze (refine/haze_horizon.hpp), on rendered frames whose haze
// grows with range (Koschmieder) and whose horizon is known exactly.
#include "horizon/eval.hpp"
#include "horizon/ghld.hpp"
#include "horizon/sim.hpp"
#include "refine/haze_horizon.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

using namespace horizon;

namespace {

// The line turned by `turn_deg` about the middle of its chord in a `size` frame, and moved
// `down_px` toward the ground.
// Whether a line's sky side is the truth's (their normals, each toward its sky, agree).
bool sky_side_of(const Line& line, const Line& truth) { return line.a * truth.a + line.b * truth.b > 0; }

Line displaced(const Line& l, cv::Size size, double turn_deg, double down_px) {
  cv::Point2d p1, p2;
  EXPECT_TRUE(clip_to_image(l, size, p1, p2));
  const cv::Point2d mid = 0.5 * (p1 + p2), sky(l.a, l.b);
  Line out =
      Line::from_angle_point(std::atan2(l.a, -l.b) + turn_deg * M_PI / 180.0, mid).oriented_toward(mid + sky * 10.0);
  out.c += down_px;
  return out;
}

struct Miss {
  double angle_deg, offset_px;  // against the truth, at the middle of the truth's chord
};
Miss miss(const Line& found, const Line& truth, cv::Size size) {
  cv::Point2d p1, p2;
  EXPECT_TRUE(clip_to_image(truth, size, p1, p2));
  double d = std::fabs(found.angle_deg() - truth.angle_deg());
  d = std::min(d, 180.0 - d);
  return {d, std::fabs(found.signed_distance(0.5 * (p1 + p2)))};
}

refine::HazeHorizonParams haze_params() {
  refine::HazeHorizonParams p;
  p.enabled = true;
  return p;
}

SceneParams hazy_scene(uint64_t seed) {
  SceneParams s;
  s.visibility_m = 1200;
  s.altitude_m = 50;
  s.seed = seed;
  return s;
}

}  // namespace

// A line found on the hazy edge lies below the horizon and, where the ground's contrast varies
// along it, at the wrong angle. The knee search turns and lifts it onto the horizon; the place
// alone, without the turn, does not get there.
TEST(HazeHorizon, TheKneeSearchTurnsAndLiftsAHazyLineOntoTheHorizon) {
  const CameraModel cam = simulated_camera({480, 300}, 73.4, Lens::kPinhole);
  refine::HazeHorizonParams no_knee = haze_params();
  no_knee.knee_reach_fraction = 0;
  no_knee.max_sky_below = 0;  // a turned line has sky under one end, as a skyline's top has
  refine::HazeHorizonWorkspace ws;
  int close_with = 0, close_without = 0, n = 0;
  for (int i = 0; i < 6; ++i, ++n) {
    const Attitude truth{-15.0 + 6.0 * i, -10.0 + 2.0 * i};
    const RenderedFrame fr = render_forward(cam, truth, 40.0 * i, {0, 0}, hazy_scene(30 + uint64_t(i)));
    ASSERT_TRUE(fr.has_horizon);
    cv::Mat gray;
    cv::cvtColor(fr.bgr, gray, cv::COLOR_BGR2GRAY);
    const Line start = displaced(fr.horizon, gray.size(), i % 2 ? 4.0 : -4.0, 30.0);
    Line with = start, without = start;
    const auto a = refine::place_in_haze(gray, with, haze_params(), ws);
    const auto b = refine::place_in_haze(gray, without, no_knee, ws);
    EXPECT_TRUE(a.moved && b.moved) << "frame " << i << " r2 " << a.r2 << " kappa " << a.kappa_px;
    const Miss mw = miss(with, fr.horizon, gray.size()), mo = miss(without, fr.horizon, gray.size());
    close_with += mw.angle_deg < 1.0 && mw.offset_px < 6.0;
    close_without += mo.angle_deg < 1.0 && mo.offset_px < 6.0;
    EXPECT_LT(mw.angle_deg, 2.0) << "frame " << i;
    EXPECT_NEAR(a.turn_deg, i % 2 ? -4.0 : 4.0, 2.0) << "frame " << i;
  }
  EXPECT_GE(close_with, n - 1) << close_with << " of " << n;
  EXPECT_LE(close_without, 1) << close_without << " of " << n;
}

// Over a hazy sea the water's wave streaks run across the horizon's far band. The knee search
// reads only the haze's band; read over the whole profile, the streaks turn the line (the
// detector end to end, random views as `horizon simulate` draws them).
TEST(HazeHorizon, WaveStreaksBelowTheHazeDoNotTurnTheLine) {
  const CameraModel cam = simulated_camera({480, 300}, 73.3, Lens::kPinhole);
  ghld::GhldParams band = ghld::GhldParams::tuned(), whole = band;
  whole.haze.knee_band_kappa = 10;  // the profile's whole ground side
  ghld::GhldDetector with_band(band), with_whole(whole);
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(-1, 1);
  double sum_band = 0, sum_whole = 0;
  int n = 0;
  for (int i = 0; i < 60; ++i) {
    SceneParams sea = hazy_scene(4100 + uint64_t(i));
    sea.surface = Surface::kSea;
    sea.visibility_m = 1500;
    const Attitude truth{60 * u(rng), 18 * u(rng)};
    const RenderedFrame fr = render_forward(cam, truth, 180 * u(rng), {1000 * u(rng), 1000 * u(rng)}, sea);
    const Detection a = with_band.detect(fr.bgr), b = with_whole.detect(fr.bgr);
    if (!fr.has_horizon || !a.has_horizon || !b.has_horizon) continue;
    sum_band += miss(a.line, fr.horizon, fr.bgr.size()).angle_deg;
    sum_whole += miss(b.line, fr.horizon, fr.bgr.size()).angle_deg;
    ++n;
  }
  ASSERT_GE(n, 30);
  std::printf("mean angle error over %d lines: haze band %.3f°, whole profile %.3f°\n", n, sum_band / n, sum_whole / n);
  EXPECT_LT(sum_band / n, 0.75);
  EXPECT_LT(sum_band, 0.85 * sum_whole);
}

// In clear air the edge is the horizon: the haze model fits no haze and the line stays.
TEST(HazeHorizon, ASharpHorizonInClearAirStaysWhereItIs) {
  const CameraModel cam = simulated_camera({480, 300}, 73.4, Lens::kPinhole);
  refine::HazeHorizonWorkspace ws;
  for (int i = 0; i < 4; ++i) {
    SceneParams clear = hazy_scene(50 + uint64_t(i));
    clear.visibility_m = 0;
    const RenderedFrame fr = render_forward(cam, {-10.0 + 7.0 * i, -6.0 + 3.0 * i}, 50.0 * i, {0, 0}, clear);
    cv::Mat gray;
    cv::cvtColor(fr.bgr, gray, cv::COLOR_BGR2GRAY);
    Line line = fr.horizon;
    const auto r = refine::place_in_haze(gray, line, haze_params(), ws);
    const Miss m = miss(line, fr.horizon, gray.size());
    EXPECT_LT(m.offset_px, 2.0) << "frame " << i << " moved " << r.moved << " shift " << r.shift_px;
    EXPECT_LT(m.angle_deg, 0.5) << "frame " << i;
  }
}

// Bad parameters are refused with the field's name.
TEST(HazeHorizon, ParametersAreValidated) {
  using P = refine::HazeHorizonParams;
  const std::vector<std::function<void(P&)>> bad = {
      [](P& p) { p.knee_reach_fraction = 0.6; },
      [](P& p) { p.max_turn_deg = -1; },
      [](P& p) { p.knee_band_kappa = 0; },
      [](P& p) { p.ridge_reach_fraction = 1.0; },
      [](P& p) { p.ridge_drop = 0; },
      [](P& p) { p.ridge_spread_ratio = -1; },
      [](P& p) { p.ridge_max_kappa_fraction = 0; },
      [](P& p) { p.max_kappa_fraction = 11; },
      [](P& p) { p.max_rise_below = -1; },
  };
  for (size_t i = 0; i < bad.size(); ++i) {
    P p = haze_params();
    bad[i](p);
    EXPECT_THROW(p.validate(), Error) << "bad parameter set " << i;
  }
  EXPECT_NO_THROW(haze_params().validate());
}

// At dusk the brightest component is often the glow: a band between the ground and a darker
// upper sky. Its longer boundary may be the glow's upper side, a line with its sky below it.
// Trying the band's other side as well puts more lines on the horizon, sky up, on random dusk
// views in haze, and reports no more upside down in the sky (those of the dehazed pass are not
// taken either way: FromHighUpTheDehazedPassReportsNoLineUpsideDown).
TEST(HazeHorizon, AGlowBandAtDuskGivesTheHorizonNotItsUpperSide) {
  const CameraModel cam = simulated_camera({480, 300}, 73.4, Lens::kPinhole);
  ghld::GhldParams with = ghld::GhldParams::tuned(), without = with;
  without.line.second_part_fraction = 0;
  ghld::GhldDetector det_with(with), det_without(without);
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SceneParams scene;
  scene.dusk = true;
  scene.visibility_m = 3000;
  int wrong_with = 0, wrong_without = 0, pass_with = 0, pass_without = 0;
  auto score = [&](const Detection& d, const RenderedFrame& fr, int& wrong, int& pass) {
    if (!d.has_horizon) return;
    const bool upright = sky_side_of(d.line, fr.horizon);
    const bool ok = upright && line_errors(d.line, fr.horizon, cam.size).pass;
    pass += ok;
    wrong += !ok;
  };
  const int n = 100;
  for (int i = 0; i < n; ++i) {
    const Attitude truth{60.0 * u(rng), 15.0 * u(rng)};
    scene.seed = 500 + uint64_t(i);
    const RenderedFrame fr = render_forward(cam, truth, 180.0 * u(rng), {0, 0}, scene);
    if (!fr.has_horizon) continue;
    score(det_with.detect(fr.bgr), fr, wrong_with, pass_with);
    score(det_without.detect(fr.bgr), fr, wrong_without, pass_without);
  }
  std::printf("dusk views: with the band's other side %d passed, %d wrong; without %d passed, %d wrong\n", pass_with,
              wrong_with, pass_without, wrong_without);
  EXPECT_LE(wrong_with, wrong_without);
  EXPECT_LE(wrong_with, 1);
  EXPECT_GT(pass_with, pass_without);
}

// Twelve views from 300 m in 3 km haze (roll within ±30°, pitch within pitch_deg ± 4°), each
// line started start_down(rng) px under the horizon (negative: above it) and placed on the
// dehazed pass (or the first, `both_ways` false) with and without the ridge: how many of each
// pass.
struct RidgeTrial {
  int n = 0, pass_with = 0, pass_without = 0;
};
template <class Start>
RidgeTrial ridge_trial(uint64_t rng_seed, uint64_t scene_seed, double pitch_deg, Start start_down,
                       bool both_ways = true) {
  const CameraModel cam = simulated_camera({480, 300}, 73.4, Lens::kPinhole);
  std::mt19937_64 rng(rng_seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SceneParams scene;
  scene.altitude_m = 300;
  scene.visibility_m = 3000;
  refine::HazeHorizonParams with = haze_params(), without = with;
  without.ridge_reach_fraction = 0;
  refine::HazeHorizonWorkspace ws;
  RidgeTrial t;
  for (int i = 0; i < 12; ++i) {
    const Attitude truth{30.0 * u(rng), pitch_deg + 4.0 * u(rng)};
    scene.seed = scene_seed + uint64_t(i);
    const RenderedFrame fr = render_forward(cam, truth, 180.0 * u(rng), {0, 0}, scene);
    if (!fr.has_horizon) continue;
    cv::Mat gray;
    cv::cvtColor(fr.bgr, gray, cv::COLOR_BGR2GRAY);
    const Line start = displaced(fr.horizon, cam.size, 0.0, start_down(rng));
    Line a = start, b = start;
    const auto fit = refine::place_in_haze(gray, a, with, ws, both_ways);
    refine::place_in_haze(gray, b, without, ws, both_ways);
    ++t.n;
    t.pass_with += fit.moved && line_errors(a, fr.horizon, cam.size).pass;
    t.pass_without += line_errors(b, fr.horizon, cam.size).pass;
  }
  return t;
}

// From 300 m in 3 km haze the ground fades into the air-light over ~100 px under the horizon, and
// a line found where its contrast returns lies that far too low: out of the placing fit's reach.
// On the dehazed pass the line is first moved up to the air-light's ridge, and the fit placed
// from there. Lines 60–110 px under the horizon are brought back within the pass test's 5 %.
TEST(HazeHorizon, FromHighUpTheRidgeOfTheAirLightBringsADeepLineBack) {
  std::uniform_real_distribution<double> depth(60.0, 110.0);
  const RidgeTrial t = ridge_trial(77, 700, 0.0, [&](std::mt19937_64& rng) { return depth(rng); });
  std::printf("deep lines from 300 m: %d of %d placed on the horizon from the ridge, %d without\n", t.pass_with, t.n,
              t.pass_without);
  ASSERT_GE(t.n, 10);
  EXPECT_GE(t.pass_with, t.n * 3 / 4);
  EXPECT_GE(t.pass_with, t.pass_without + t.n / 2);
}

// The first pass's sky mask may take in the fogged band too, its edge found where the ground's
// contrast returns. The ridge is sought there as well, so such a line is brought back without the
// dehazed pass.
TEST(HazeHorizon, FromHighUpTheFirstPassBringsADeepLineBackToo) {
  std::uniform_real_distribution<double> depth(60.0, 110.0);
  const RidgeTrial t = ridge_trial(
      78, 710, 0.0, [&](std::mt19937_64& rng) { return depth(rng); }, false);
  std::printf("deep lines from 300 m, first pass: %d of %d placed on the horizon from the ridge, %d without\n",
              t.pass_with, t.n, t.pass_without);
  ASSERT_GE(t.n, 10);
  EXPECT_GE(t.pass_with, t.n * 3 / 4);
  EXPECT_GE(t.pass_with, t.pass_without + t.n / 2);
}

// A line that already lies at the air-light's ridge, or above it in the sky, is placed from there
// as from a ridge climbed to: from 300 m the haze's scale κ = β·h·f (~125 px) lies beyond the
// usual κ range, and a fit held to that range explains the ground's slow return with a smaller κ
// and a horizon placed lower. Lines started on the horizon or up to 10 px above it, nose down (a
// short sky, a long ground run), stay within the pass test's 5 % with the ridge's range; held to
// the usual range, many are taken down.
TEST(HazeHorizon, FromHighUpALineAtTheRidgeIsFittedWithTheRidgesRange) {
  std::uniform_real_distribution<double> above(0.0, 10.0);
  const RidgeTrial t = ridge_trial(79, 720, -12.0, [&](std::mt19937_64& rng) { return -above(rng); });
  std::printf("lines at the ridge from 300 m: %d of %d on the horizon with the ridge's range, %d without\n",
              t.pass_with, t.n, t.pass_without);
  ASSERT_GE(t.n, 10);
  EXPECT_GE(t.pass_with, t.n * 3 / 4);
  EXPECT_GE(t.pass_with, t.pass_without + t.n / 3);
}

// From 300 m in 3 km haze the first pass often finds no sky, and on the dehazed frame the sky is
// the noisiest part (dehazing divides by its small transmission), so the brightest component
// there may be the fogged ground under the horizon, its line read with the sky below it. Such a
// line is not taken: on random views no line is reported upside down, and the upright lines
// still are.
TEST(HazeHorizon, FromHighUpTheDehazedPassReportsNoLineUpsideDown) {
  const CameraModel cam = simulated_camera({480, 300}, 73.4, Lens::kPinhole);
  ghld::GhldDetector det(ghld::GhldParams::tuned());
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SceneParams scene;
  scene.altitude_m = 300;
  scene.visibility_m = 3000;
  int n = 0, upright = 0, inverted = 0, refused = 0;
  for (int i = 0; i < 100; ++i) {
    const Attitude truth{60.0 * u(rng), 9.0 + 9.0 * u(rng)};  // nose up: the fogged band under more sky
    scene.seed = 1000 + uint64_t(i);
    const RenderedFrame fr = render_forward(cam, truth, 180.0 * u(rng), {0, 0}, scene);
    if (!fr.has_horizon) continue;
    ++n;
    const Detection d = det.detect(fr.bgr);
    if (d.reason_code == Reason::kInvertedInHaze) {  // the line refused is given as the candidate
      EXPECT_TRUE(d.candidate && !d.has_horizon && d.line.valid() && !d.reason.empty());
      refused += !sky_side_of(d.line, fr.horizon);
    }
    if (!d.has_horizon) continue;
    const bool up = sky_side_of(d.line, fr.horizon);
    upright += up;
    inverted += !up;
  }
  std::printf("views from 300 m in haze: %d, lines reported upright %d, upside down %d; %d refused upside down\n", n,
              upright, inverted, refused);
  ASSERT_GE(n, 80);
  EXPECT_EQ(inverted, 0);
  EXPECT_GT(refused, 0);
  EXPECT_GE(upright, n / 4);
}

// Clutter is not haze: the mean profile across a line under a skyline of buildings brightens up
// through the blocks' tops to the sky, a ridge the fogged band's would look like. The band
// climbed is far less uniform along the line than the sky, so the ridge is not taken there, and
// the detector's lines on random views of such a skyline are no worse for the ridge than without
// the uniformity test.
TEST(HazeHorizon, TheRidgeIsNotSoughtThroughClutter) {
  const CameraModel cam = simulated_camera({480, 300}, 73.4, Lens::kPinhole);
  ghld::GhldParams with = ghld::GhldParams::tuned(), ungated = with;
  ungated.haze.ridge_spread_ratio = 1e9;
  ghld::GhldDetector det_with(with), det_ungated(ungated);
  std::mt19937_64 rng(37);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SceneParams scene;
  scene.altitude_m = 2;
  scene.skyline = Skyline::kBuildings;
  int wrong_with = 0, wrong_ungated = 0;
  auto wrong = [&](const Detection& d, const RenderedFrame& fr) {
    return d.has_horizon && !line_errors(d.line, fr.horizon, cam.size).pass;
  };
  for (int i = 0; i < 60; ++i) {
    const Attitude truth{60.0 * u(rng), 15.0 * u(rng)};
    scene.seed = 900 + uint64_t(i);
    const RenderedFrame fr = render_forward(cam, truth, 180.0 * u(rng), {0, 0}, scene);
    if (!fr.has_horizon) continue;
    wrong_with += wrong(det_with.detect(fr.bgr), fr);
    wrong_ungated += wrong(det_ungated.detect(fr.bgr), fr);
  }
  std::printf("buildings: %d wrong lines with the uniformity test, %d without\n", wrong_with, wrong_ungated);
  EXPECT_LT(wrong_with, wrong_ungated);
}

// A sky brightest some way above the horizon (the sun's side, a bright haze layer) is a ridge
// with a uniform band under it, as the fogged ground's is. Here the horizon is where the line was
// found: a blurred step into a textured ground under light haze (κ = 15 px), under a sky that
// brightens by 10–20 grey levels over 50–80 px above it (beyond the placing fit's reach) and
// darkens above that. The ridge's fit from there cannot make that step as well as the line's
// fit, so the line stays on the horizon (taking the ridge whenever its fit is good enough, about
// two thirds of these lines are lifted into the sky).
TEST(HazeHorizon, ABrightBandOfSkyAboveTheHorizonDoesNotLiftTheLine) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  refine::HazeHorizonWorkspace ws;
  const cv::Size size(480, 300);
  int n = 0, stayed = 0;
  for (int i = 0; i < 20; ++i) {
    const double roll_deg = 25.0 * u(rng), band_px = 65.0 + 15.0 * u(rng), rise = 15.0 + 5.0 * u(rng);
    const cv::Point2d mid(240.0 + 40.0 * u(rng), 150.0 + 40.0 * u(rng));
    const Line truth = Line::from_angle_point(roll_deg * M_PI / 180.0, mid).oriented_toward(mid - cv::Point2d(0, 50));
    cv::Mat ground(size.height / 12 + 1, size.width / 12 + 1, CV_32F);
    cv::randu(ground, 90.0, 170.0);
    cv::resize(ground, ground, size, 0, 0, cv::INTER_NEAREST);
    cv::Mat gray(size, CV_8U);
    const double air = 195.0, kappa = 15.0;
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const double s = -truth.signed_distance({double(x), double(y)});  // into the ground
        const double up = std::min(-s, band_px);                          // into the band
        const double sky = air + rise * (1.0 - std::exp(-3.0 * up / band_px)) - 0.15 * std::max(0.0, -s - band_px);
        const double v = s <= 0 ? sky : air + (ground.at<float>(y, x) - air) * std::exp(-kappa / s);
        gray.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(v);
      }
    cv::GaussianBlur(gray, gray, cv::Size(0, 0), 3.0);
    Line line = truth;
    refine::place_in_haze(gray, line, haze_params(), ws, false);
    ++n;
    stayed += line_errors(line, truth, size).pass;
  }
  std::printf("horizons under a bright sky band: %d of %d stay on the horizon\n", stayed, n);
  EXPECT_GE(stayed, n * 9 / 10);
}

// Clutter's top is not a horizon in haze: over a skyline of buildings seen from 2 m up, the mean
// profile across the line brightens through the blocks' tops to the sky as a fogged band's does,
// and the placing fit may put the horizon there, tens of pixels above the blocks' floor. Under
// such a line sky and blocks alternate along it, which haze never makes (it dims the ground's
// texture and its contrast alike), so the move is not kept: fewer wrong lines than without the
// test. Seed 205 is the set (`horizon simulate --skyline buildings --seed 205`) on which these
// lines were found; the ratio's limit lies between haze's and clutter's (docs/design.md, 9).
TEST(HazeHorizon, ALineOnTheClutterTopIsNotTakenForHaze) {
  test::TempDir dir("clutter_top");
  SimOptions o;
  o.frames = 60;
  o.seed = o.scene.seed = 205;  // as `horizon simulate --seed` sets them
  o.scene.altitude_m = 2;
  o.scene.skyline = Skyline::kBuildings;
  const auto rows = simulate_dataset(dir.path.string(), o);
  ghld::GhldParams with = ghld::GhldParams::tuned(), without = with;
  without.haze.max_sky_below = 0;
  ghld::GhldDetector det_with(with), det_without(without);
  int wrong_with = 0, wrong_without = 0, n = 0;
  for (const auto& r : rows) {
    if (!r.has_horizon) continue;
    const cv::Mat bgr = cv::imread((dir.path / "images" / r.filename).string());
    ASSERT_FALSE(bgr.empty()) << r.filename;
    auto wrong = [&](const Detection& d) { return d.has_horizon && !line_errors(d.line, r.horizon, bgr.size()).pass; };
    ++n;
    wrong_with += wrong(det_with.detect(bgr));
    wrong_without += wrong(det_without.detect(bgr));
  }
  std::printf("buildings: %d of %d lines wrong with the clutter test, %d without\n", wrong_with, n, wrong_without);
  EXPECT_LT(wrong_with, wrong_without);
}

// A sea in clear air mirrors the sky ever more brightly toward grazing, so its brightness falls
// smoothly away from the horizon as fogged ground's does, and the haze's shape fits it from 15–20
// px too high, in the sky. The horizon is the brightest level along the normal, both for the
// fogged ground and for the sea, so a line placed above that ridge comes down to it: over
// rendered seas in clear air, under a blue and an overcast sky, fewer wrong lines than without
// the test and nine in ten pass.
TEST(HazeHorizon, OverASeaInClearAirTheLineIsNotLiftedIntoTheSky) {
  ghld::GhldParams with = ghld::GhldParams::tuned(), without = with;
  without.haze.max_rise_below = 0;
  ghld::GhldDetector det_with(with), det_without(without);
  int wrong_with = 0, wrong_without = 0, pass_with = 0, n = 0;
  for (const bool overcast : {false, true}) {
    test::TempDir dir(overcast ? "sea_overcast" : "sea_clear");
    SimOptions o;
    o.frames = 30;
    o.seed = o.scene.seed = overcast ? 813 : 812;  // as `horizon simulate --seed` sets them
    o.scene.surface = Surface::kSea;
    o.scene.overcast = overcast;
    const auto rows = simulate_dataset(dir.path.string(), o);
    for (const auto& r : rows) {
      if (!r.has_horizon) continue;
      const cv::Mat bgr = cv::imread((dir.path / "images" / r.filename).string());
      ASSERT_FALSE(bgr.empty()) << r.filename;
      const auto pass = [&](const Detection& d) { return line_errors(d.line, r.horizon, bgr.size()).pass; };
      const Detection a = det_with.detect(bgr), b = det_without.detect(bgr);
      ++n;
      pass_with += a.has_horizon && pass(a);
      wrong_with += a.has_horizon && !pass(a);
      wrong_without += b.has_horizon && !pass(b);
    }
  }
  std::printf("sea in clear air: %d of %d pass, %d wrong lines with the ridge test, %d without\n", pass_with, n,
              wrong_with, wrong_without);
  EXPECT_LT(wrong_with, wrong_without);
  EXPECT_GE(pass_with, 0.9 * n);
}
