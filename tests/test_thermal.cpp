// Thermal infrared and the sky's polarity; the Earth's curvature and the horizon's dip; the
// edge's refinements in haze, glare and low light.
#include "ghld/cascade.hpp"
#include "horizon/attitude.hpp"
#include "horizon/detector.hpp"
#include "horizon/eval.hpp"
#include "horizon/frame_source.hpp"
#include "horizon/ghld.hpp"
#include "horizon/image.hpp"
#include "horizon/pipeline.hpp"
#include "horizon/sim.hpp"
#include "refine/edge_refine.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

using namespace horizon;

namespace {
SceneParams thermal_scene(Surface surface, uint64_t seed) {
  SceneParams s;
  s.thermal = true;
  s.surface = surface;
  s.seed = seed;
  return s;
}

double roll_error_deg(double a, double b) { return std::fabs(wrap_deg_180(a - b)); }

// Renders `frames` thermal views into `dir` and gives the options that evaluate them with the
// camera file the renderer wrote beside them.
EvalOptions rendered_thermal_set(const std::filesystem::path& dir, Views views, int frames, uint64_t seed) {
  SimOptions o;
  o.frames = frames;
  o.seed = o.scene.seed = seed;
  o.scene.thermal = true;
  o.views = views;
  simulate_dataset(dir.string(), o);
  EvalOptions e;
  e.dataset = dir.string();
  e.pipeline.camera = CameraModel::from_yaml((dir / "camera.yaml").string());
  return e;
}
}  // namespace

TEST(Thermal, TheRenderedSkyIsColderThanTheGroundAndFramesAre16Bit) {
  const CameraModel cam = test::test_camera();
  for (Surface s : {Surface::kLand, Surface::kSea}) {
    const RenderedFrame fr = render_forward(cam, {0, 0}, 0, {0, 0}, thermal_scene(s, 3));
    ASSERT_EQ(fr.raw16.type(), CV_16U);
    ASSERT_EQ(fr.bgr.type(), CV_8UC3);
    const double sky = cv::mean(fr.raw16, fr.sky_mask)[0], ground = cv::mean(fr.raw16, ~fr.sky_mask)[0];
    EXPECT_LT(sky + 200, ground) << surface_name(s);  // a few K colder, at ~40 counts per K
    double lo = 0, hi = 0;
    cv::minMaxLoc(fr.raw16, &lo, &hi);
    EXPECT_GT(lo, 4000);  // radiometric counts around 8000, far from the 16-bit range's ends
    EXPECT_LT(hi, 12000);
  }
}

// The default detector decides per frame that a thermal sky is the darker side, and its roll
// is then right; taking the sky as the brighter side turns the attitude upside down.
TEST(Thermal, AutoPolarityFindsTheColdSkyOverLandAndSea) {
  const CameraModel cam = test::test_camera();
  auto automatic = make_detector({});
  DetectorOptions bright_opts;
  bright_opts.sky_polarity = SkyPolarity::kBright;
  auto bright = make_detector(bright_opts);
  int right_auto = 0, right_bright = 0, n = 0;
  for (Surface s : {Surface::kLand, Surface::kSea})
    for (int i = 0; i < 6; ++i, ++n) {
      const Attitude truth{-40.0 + 16.0 * i, -6.0 + 2.5 * i};
      const RenderedFrame fr = render_forward(cam, truth, 30.0 * i, {0, 0}, thermal_scene(s, 20 + uint64_t(i)));
      const Detection a = automatic->detect(fr.bgr), b = bright->detect(fr.bgr);
      const auto right = [&](const Detection& d) {
        return (d.has_horizon || d.candidate) &&
               roll_error_deg(attitude_from_line(d.line, cam).roll_deg, truth.roll_deg) < 3.0;
      };
      right_auto += right(a);
      right_bright += right(b);
      if (a.has_horizon || a.candidate) { EXPECT_TRUE(a.sky_darker) << surface_name(s) << " frame " << i; }
    }
  EXPECT_GE(right_auto, n - 2) << right_auto << " of " << n;
  EXPECT_LE(right_bright, 2) << right_bright << " of " << n;
}

// A cold sky brightens all the way down to the horizon, and the sea just below it mirrors sky
// from a few degrees up: the step at the horizon may go either way, and neither end of the
// profile is a level to depart from. The break between the two ramps is the edge, found from
// boundary points deep in the ground, for a step of either sign.
TEST(ColdSkyEdge, TheBreakBetweenTwoRampsIsTheHorizonWhicheverWayItSteps) {
  const double horizon_y = 120.4;
  for (double step : {-30.0, 25.0}) {
    cv::Mat g(300, 480, CV_8U);
    cv::RNG rng(7);
    for (int y = 0; y < g.rows; ++y)
      for (int x = 0; x < g.cols; ++x) {
        // Pixel y covers [y − 0.5, y + 0.5]: the share of it above the horizon is sky.
        const double sky_share = std::clamp(horizon_y - (y - 0.5), 0.0, 1.0);
        const double sky = 60.0 + 140.0 * std::exp(-(horizon_y - y) / 40.0);  // 200 at the horizon
        const double ground = 200.0 + step + 0.8 * (y - horizon_y) + rng.gaussian(4.0);
        g.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(sky_share * sky + (1 - sky_share) * ground);
      }
    std::vector<cv::Point2d> boundary;  // the segmentation's boundary, 22 px into the ground
    for (int x = 0; x < g.cols; x += 2) boundary.emplace_back(x, horizon_y + 22);
    const Line start = Line::through({0, horizon_y + 22}, {479, horizon_y + 22}).oriented_toward({240, 0});
    refine::EdgeRefineParams p;
    p.enabled = true;
    const auto out = refine::refine_on_edges(g, start, boundary, p, refine::EdgeSide::kGround);
    ASSERT_TRUE(out.found) << "step " << step;
    EXPECT_LT(std::fabs(out.line.signed_distance({240, horizon_y})), 0.5) << "step " << step;
    EXPECT_LT(std::fabs(out.line.angle_deg()), 0.2) << "step " << step;
    EXPECT_LT(out.transition_px, 4.0) << "step " << step;
  }
}

// The sun just above a level horizon: its glare clips the sky around it and lifts the ground
// under it to the sensor's top, so the segmentation's boundary dips into a clipped pocket below
// the horizon. Neither the floor, which takes the lowest of the boundary as the horizon, nor the
// band fit, which a pocket near one end tilts, may follow the pocket.
namespace {
constexpr double kGlareHorizonY = 150.3;  // a level horizon
struct GlareFrame {
  cv::Mat gray;
  std::vector<cv::Point2d> boundary;  // the horizon, and under the sun the clipped pocket's bottom
  double deepest_px = 0;
};
// `glare` grey levels at the sun, falling off over reach_px, added to a sky at 235 and to a
// ground at `ground`.
GlareFrame glare_frame(cv::Point2d sun, double glare, double reach_px, double ground = 90.0) {
  GlareFrame f;
  f.gray.create(300, 480, CV_8U);
  cv::RNG rng(9);
  for (int y = 0; y < f.gray.rows; ++y)
    for (int x = 0; x < f.gray.cols; ++x) {
      const double sky_share = std::clamp(kGlareHorizonY - (y - 0.5), 0.0, 1.0);
      const double lift = glare * std::exp(-cv::norm(cv::Point2d(x, y) - sun) / reach_px);
      const double v = sky_share * 235.0 + (1 - sky_share) * (ground + rng.gaussian(4.0)) + lift;
      f.gray.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(v);
    }
  for (int x = 0; x < f.gray.cols; x += 2) {
    int y = int(kGlareHorizonY);
    while (y + 1 < f.gray.rows && f.gray.at<uint8_t>(y + 1, x) >= 250) ++y;
    f.boundary.emplace_back(x, y + 0.5);
    f.deepest_px = std::max(f.deepest_px, y + 0.5 - kGlareHorizonY);
  }
  return f;
}
// The line refined from the boundary, and its distance from the horizon at the frame's middle
// (> 0: under it).
struct GlareLine {
  Line line;
  double below_px;
};
GlareLine refine_glare(const GlareFrame& f, const refine::EdgeRefineParams& p) {
  const Line start = Line::through({0, kGlareHorizonY}, {479, kGlareHorizonY}).oriented_toward({240, 0});
  const auto out = refine::refine_on_edges(f.gray, start, f.boundary, p);
  EXPECT_TRUE(out.found);
  return {out.line, out.line.signed_distance({240, kGlareHorizonY})};
}
}  // namespace

TEST(GlareEdge, TheClippedPocketUnderTheSunIsNotTheSkylinesFloor) {
  const GlareFrame f = glare_frame({300, kGlareHorizonY - 35}, 500, 45);
  ASSERT_GT(f.deepest_px, 10.0);
  refine::EdgeRefineParams p = ghld::GhldParams::tuned().edges;
  const GlareLine out = refine_glare(f, p);
  EXPECT_LT(std::fabs(out.below_px), 0.5);
  EXPECT_LT(std::fabs(out.line.angle_deg()), 0.3);
  p.clipped_level = 256;  // every profile taken as it is: the floor drops into the pocket
  EXPECT_GT(refine_glare(f, p).below_px, 5.0);
}

TEST(GlareEdge, APocketNearOneEndDoesNotTiltTheLine) {
  const GlareFrame f = glare_frame({40, kGlareHorizonY - 8}, 3000, 12);
  ASSERT_GT(f.deepest_px, 10.0);
  refine::EdgeRefineParams p = ghld::GhldParams::tuned().edges;
  const GlareLine out = refine_glare(f, p);
  EXPECT_LT(std::fabs(out.below_px), 0.5);
  EXPECT_LT(std::fabs(out.line.angle_deg()), 0.01);
  p.glare_pocket_sigmas = 1e9;  // the band fit takes the pocket in
  EXPECT_GT(std::fabs(refine_glare(f, p).line.angle_deg()), 0.04);
}

// A thermal camera's image under an OSD drawn in colour (an FPV goggle's or a DVR's) is still a
// grey camera's: its text, gauges and recording dot colour a few per cent of the frame, so the
// cold sky is still found as the dark side. Read as a colour frame, its sky would be the warm
// ground, upside down. Here yellow text, a green gauge and a red dot cover about 4 % of each
// frame; the renderer's own OSD (`horizon simulate --thermal --osd`) is checked end to end too.
TEST(Thermal, AColourOverlayOverAThermalImageKeepsTheColdSky) {
  const CameraModel cam = test::test_camera();
  auto det = make_detector({});
  int upright = 0, n = 0;
  for (Surface s : {Surface::kLand, Surface::kSea})
    for (int i = 0; i < 4; ++i, ++n) {
      const Attitude truth{-30.0 + 20.0 * i, -5.0 + 3.0 * i};
      cv::Mat bgr = render_forward(cam, truth, 40.0 * i, {0, 0}, thermal_scene(s, 80 + uint64_t(i))).bgr.clone();
      const int W = bgr.cols, H = bgr.rows;
      for (int row = 0; row < 3; ++row)
        cv::putText(bgr, "ALT 120m  SPD 14  4S 15.2V", {W / 20, H / 10 + row * H / 8}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
                    {0, 230, 255}, 2);
      cv::rectangle(bgr, cv::Rect(W * 3 / 4, H * 4 / 5, W / 6, H / 40), {40, 220, 40}, cv::FILLED);
      cv::circle(bgr, {W - W / 12, H / 12}, H / 40, {30, 30, 230}, cv::FILLED);
      EXPECT_TRUE(ghld::is_grey_frame(bgr)) << surface_name(s) << " frame " << i;
      const Detection d = det->detect(bgr);
      upright += (d.has_horizon || d.candidate) && d.sky_darker &&
                 roll_error_deg(attitude_from_line(d.line, cam).roll_deg, truth.roll_deg) < 10.0;
    }
  EXPECT_EQ(upright, n) << "lines with the cold sky on their sky side, roll within 10°";
  // The renderer's OSD over thermal views, and over daylight views, whose frames stay colour.
  for (bool thermal : {true, false}) {
    test::TempDir dir(thermal ? "thermal_osd" : "daylight_osd");
    SimOptions o;
    o.frames = 12;
    o.seed = o.scene.seed = 4801;
    o.scene.thermal = thermal;
    o.osd = true;
    simulate_dataset(dir.path.string(), o);
    for (const auto& f : std::filesystem::directory_iterator(dir.path / "images"))
      EXPECT_EQ(ghld::is_grey_frame(cv::imread(f.path().string())), thermal) << f.path().filename();
  }
}

// A grey frame's line with its sky below it is given as the candidate: the frame alone cannot
// tell a camera flying inverted from the other polarity upright. Over thin thermal skies (the
// cold sky 2–10 % of the frame, which the dark side's filters may miss) the warm ground was taken
// for the sky, upside down, at up to 0.94; now no reported line has its sky below it. A
// polarity fixed by the caller is trusted: a grey daylight view turned upside down keeps its
// inverted line with `--sky-polarity bright`.
TEST(Thermal, AGreyFramesLineWithItsSkyBelowIsACandidate) {
  test::TempDir dir("thermal_thin");
  const EvalOptions e = rendered_thermal_set(dir.path, Views::kThinSky, 30, 5321);
  int sky_below = 0, reported = 0;
  for (const auto& f : evaluate_dataset(e)) {
    reported += f.predicted_has;
    sky_below += f.predicted_has && f.result.detection.line.b > 0;
  }
  EXPECT_EQ(sky_below, 0) << "of " << reported << " lines reported over 30 thin thermal skies";
  // Where the cold sky's first line is refused the coldest component is tried next
  // (GhldParams::cold_rival_sky); without it those first lines are the candidates.
  ghld::GhldParams first_only = ghld::GhldParams::tuned();
  first_only.band = SpectralBand::kThermal;
  first_only.cold_rival_sky = false;
  ghld::GhldDetector det(first_only);
  int refused = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path / "images")) {
    const Detection d = det.detect(read_image_bgr8(entry.path().string()));
    refused += d.reason_code == Reason::kInvertedGrey;
  }
  EXPECT_GE(refused, 2) << "lines given as candidates for their side";

  const CameraModel cam = test::test_camera();
  cv::Mat grey;
  cv::cvtColor(render_forward(cam, {10, 0}, 0, {0, 0}, test::clean_scene()).bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey, cv::COLOR_GRAY2BGR);
  cv::rotate(grey, grey, cv::ROTATE_180);  // flying inverted: the bright sky below
  const Detection automatic = make_detector({})->detect(grey);
  EXPECT_FALSE(automatic.has_horizon && !automatic.line.valid()) << automatic.reason;
  if (automatic.has_horizon) { EXPECT_GT(-automatic.line.b, 0.0) << "a reported line has its sky above it"; }
  DetectorOptions bright;
  bright.sky_polarity = SkyPolarity::kBright;
  const Detection fixed = make_detector(bright)->detect(grey);
  ASSERT_TRUE(fixed.has_horizon) << fixed.reason;
  EXPECT_GT(fixed.line.b, 0.0) << "the sky below the line, as the caller's polarity says";
}

// Over a rendered sea the line is placed at the sea-sky line itself, not in the sea below it.
TEST(Thermal, TheSeaSkyLineIsPlacedAtTheHorizon) {
  const CameraModel cam = test::test_camera();
  auto det = make_detector({});
  std::vector<double> offsets_px;
  for (int i = 0; i < 12; ++i) {
    const Attitude truth{-33.0 + 6.0 * i, -9.0 + 1.5 * i};
    const RenderedFrame fr =
        render_forward(cam, truth, 29.0 * i, {0, 0}, thermal_scene(Surface::kSea, 60 + uint64_t(i)));
    const Detection d = det->detect(fr.bgr);
    if (!(d.has_horizon || d.candidate)) continue;
    const cv::Point2d c(cam.cx, cam.cy);
    offsets_px.push_back(std::fabs(d.line.signed_distance(c) - fr.horizon.signed_distance(c)));
  }
  ASSERT_GE(offsets_px.size(), 10u);
  std::sort(offsets_px.begin(), offsets_px.end());
  EXPECT_LT(offsets_px[offsets_px.size() / 2], 1.5) << "median offset at the image centre, px";
  EXPECT_LT(offsets_px[offsets_px.size() - 2], 0.05 * cam.size.height) << "second largest offset, px";
}

TEST(Thermal, VisibleFramesKeepTheBrightSky) {
  const CameraModel cam = test::test_camera();
  auto det = make_detector({});
  for (int i = 0; i < 6; ++i) {
    const Attitude truth{-30.0 + 12.0 * i, -8.0 + 3.0 * i};
    SceneParams sc;
    sc.seed = 40 + uint64_t(i);
    const Detection d = det->detect(render_forward(cam, truth, 0, {0, 0}, sc).bgr);
    ASSERT_TRUE(d.has_horizon) << d.reason;
    EXPECT_FALSE(d.sky_darker);
  }
  // Looking down at the fields: a dark candidate alone is no cold sky in a colour frame.
  const Detection ground = det->detect(render_forward(cam, {0, -60}, 0, {0, 0}, test::clean_scene()).bgr);
  EXPECT_FALSE(ground.has_horizon);
}

TEST(Thermal, HsvRefusesADarkSky) {
  DetectorOptions o;
  o.method = Method::kHsv;
  o.sky_polarity = SkyPolarity::kDark;
  EXPECT_THROW(make_detector(o), Error);
  o.sky_polarity = SkyPolarity::kBright;
  EXPECT_NO_THROW(make_detector(o));
  o.sky_polarity.reset();
  o.band = SpectralBand::kThermal;
  EXPECT_THROW(make_detector(o), Error);
}

// Looking down at the fields, a warm field beside a cool one is, on one grey frame, a bright sky
// over dark ground. The camera file of a thermal camera says the sky is the cold side, and the
// ground alone is then no horizon; a file that does not say leaves each frame to tell its side.
TEST(Thermal, AThermalCamerasGroundIsNoBrightSky) {
  test::TempDir dir("thermal_ground");
  EvalOptions e = rendered_thermal_set(dir.path, Views::kNoHorizon, 40, 1093);
  ASSERT_EQ(e.pipeline.camera->band, SpectralBand::kThermal) << "the renderer's camera file names its band";
  // Lines reported; and of the lines refused with their sky below them, those whose reason says
  // what the band leaves possible (a field's edge, a camera flying inverted).
  const auto count = [](const Detection& d, int& n, int& field_edges) {
    n += d.has_horizon;
    field_edges += d.reason_code == Reason::kInvertedGrey && d.reason.find("a field's edge") != std::string::npos;
  };
  const auto reported = [&](int* field_edges) {
    int n = 0;
    for (const auto& f : evaluate_dataset(e)) count(f.result.detection, n, *field_edges);
    return n;
  };
  int edges_thermal = 0, edges_format = 0, edges_unknown = 0;
  const int thermal = reported(&edges_thermal);
  // Without a band the frames' format tells it: 16-bit grey is a radiometric thermal core's.
  e.pipeline.camera->band = SpectralBand::kUnknown;
  const int format = reported(&edges_format);
  // The same frames as 8-bit grey (a recorder's video of the camera) tell nothing.
  Pipeline pipe(e.pipeline);
  int unknown = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path / "images")) {
    SpectralBand told = SpectralBand::kThermal;
    const cv::Mat bgr = read_image_bgr8(entry.path().string(), kDefaultMaxImagePixels, &told);
    ASSERT_EQ(told, SpectralBand::kThermal) << entry.path() << ": a 16-bit grey frame";
    count(pipe.process(bgr).detection, unknown, edges_unknown);
  }
  // The coldest field's line, tried where the first line is refused (GhldParams::cold_rival_sky),
  // stands on one of these views.
  EXPECT_LE(thermal, 2) << "of 40 views without a horizon, with the band";
  EXPECT_EQ(format, thermal) << "the band the 16-bit frames tell";
  EXPECT_EQ(edges_format, edges_thermal);
  EXPECT_GE(unknown, 5) << "of 40 views without a horizon as 8-bit frames, each frame telling its side";
  EXPECT_GE(edges_thermal, 5) << "cool fields' edges under warmer ground, with the band";
  EXPECT_EQ(edges_unknown, 0) << "without the band the reason is that the frame cannot tell its side";
}

TEST(Thermal, OnlyASingleChannel16BitImageTellsItsBand) {
  EXPECT_EQ(band_of_image(cv::Mat(4, 4, CV_16UC1, cv::Scalar(1000))), SpectralBand::kThermal);
  EXPECT_EQ(band_of_image(cv::Mat(4, 4, CV_8UC1, cv::Scalar(10))), SpectralBand::kUnknown);
  EXPECT_EQ(band_of_image(cv::Mat(4, 4, CV_16UC3, cv::Scalar::all(1000))), SpectralBand::kUnknown);
  EXPECT_EQ(band_of_image(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(10))), SpectralBand::kUnknown);
  EXPECT_EQ(band_of_image(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0.5))), SpectralBand::kUnknown);
  EXPECT_EQ(band_of_image(cv::Mat()), SpectralBand::kUnknown);
}

// A band the options give is kept whatever the frame's format: a visible camera's 16-bit grey
// frames keep the bright sky.
TEST(Thermal, AGivenBandOutweighsTheFormat) {
  const CameraModel cam = CameraModel::from_hfov({480, 300}, 73.3);
  SceneParams sc = test::clean_scene();
  const cv::Mat bgr = render_forward(cam, {8, 2}, 0, {0, 0}, sc).bgr;
  PipelineOptions o;
  o.detector.band = SpectralBand::kVisible;
  Pipeline visible(o);
  const FrameResult r = visible.process(bgr, nullptr, SpectralBand::kThermal);
  ASSERT_TRUE(r.detection.has_horizon) << r.detection.reason;
  EXPECT_FALSE(r.detection.sky_darker);
  EXPECT_LT(roll_error_deg(r.attitude.roll_deg, 8), 1.0);
  // Unknown in the options: the thermal format makes the bright daylight sky no sky.
  Pipeline unknown{PipelineOptions{}};
  const FrameResult t = unknown.process(bgr, nullptr, SpectralBand::kThermal);
  EXPECT_FALSE(t.detection.has_horizon && !t.detection.sky_darker) << "a bright sky under the thermal band";
}

// Over a horizon the band changes nothing the frame told already: the cold sky, and the roll.
TEST(Thermal, AThermalBandKeepsTheColdSkysLines) {
  const CameraModel cam = test::test_camera();
  DetectorOptions thermal;
  thermal.band = SpectralBand::kThermal;
  auto det = make_detector(thermal);
  int right = 0, n = 0;
  for (Surface s : {Surface::kLand, Surface::kSea})
    for (int i = 0; i < 6; ++i, ++n) {
      const Attitude truth{-40.0 + 16.0 * i, -6.0 + 2.5 * i};
      const RenderedFrame fr = render_forward(cam, truth, 30.0 * i, {0, 0}, thermal_scene(s, 20 + uint64_t(i)));
      const Detection d = det->detect(fr.bgr);
      if (!d.has_horizon) continue;
      EXPECT_TRUE(d.sky_darker) << surface_name(s) << " frame " << i;
      right += roll_error_deg(attitude_from_line(d.line, cam).roll_deg, truth.roll_deg) < 3.0;
    }
  EXPECT_GE(right, n - 2) << right << " of " << n;
}

TEST(Dip, MatchesTheGeometryAndRefractionLowersIt) {
  EXPECT_NEAR(horizon_dip_deg(100, 0), 0.321, 0.002);
  EXPECT_NEAR(horizon_dip_deg(1000, 0), 1.015, 0.003);
  EXPECT_NEAR(horizon_dip_deg(3000, 0), 1.758, 0.004);
  EXPECT_NEAR(horizon_dip_deg(1000) / horizon_dip_deg(1000, 0), std::sqrt(1 - kStandardRefraction), 0.002);
  EXPECT_EQ(horizon_dip_deg(0), 0.0);
  EXPECT_EQ(horizon_dip_deg(-5), 0.0);
  EXPECT_THROW(horizon_dip_deg(NAN), Error);
  EXPECT_THROW(horizon_dip_deg(100, 1.0), Error);
}

TEST(Dip, TheDippedLineInverts) {
  CameraModel cam = test::test_camera();
  cam.R_body_cam = cam.R_body_cam * rot_x(0.05) * rot_y(-0.03);  // a slightly misaligned mount
  CameraModel narrow = test::test_camera({480, 300}, 2.0);       // where chord and tangent agree
  narrow.R_body_cam = cam.R_body_cam;
  for (const Attitude a : {Attitude{0, 0}, Attitude{35, -0.5}, Attitude{-55, 0.4}}) {
    const Line l = dipped_line_from_attitude(a, narrow, 1.5);
    const Attitude back = attitude_from_dipped_line(l, narrow, 1.5);
    EXPECT_NEAR(back.roll_deg, a.roll_deg, 1e-3);
    EXPECT_NEAR(back.pitch_deg, a.pitch_deg, 1e-3);
    // Seen without the correction, the nose reads high by the dip.
    EXPECT_NEAR(attitude_from_line(l, narrow).pitch_deg - a.pitch_deg, 1.5, 0.05);
  }
  // Across a wide frame the fitted line is a chord of the dipped horizon's curved image, lower
  // than its tangent at the view's azimuth: read as a tangent, the nose would be high by ~9 %.
  const Attitude level{0, 0};
  const Line tangent = dipped_line_from_attitude(level, cam, 1.5);
  EXPECT_LT(attitude_from_dipped_line(tangent, cam, 1.5).pitch_deg, -0.05);
}

// The rendered sky mask is the round Earth's: its horizon is the dipped line.
TEST(Dip, TheRendererSeesTheHorizonTheDipLow) {
  const CameraModel cam = test::test_camera();
  SceneParams sc = test::clean_scene();
  sc.altitude_m = 3000;
  const RenderedFrame fr = render_forward(cam, {0, 0}, 0, {0, 0}, sc);
  const double dip = horizon_dip_deg(3000);
  const double row_px = cam.cy + cam.fy * std::tan(dip * kRadPerDeg);  // along the optical axis
  const int col = int(cam.cx);
  EXPECT_EQ(fr.sky_mask.at<uint8_t>(int(std::floor(row_px - 1.0)), col), 255);
  EXPECT_EQ(fr.sky_mask.at<uint8_t>(int(std::ceil(row_px + 1.0)), col), 0);
  EXPECT_NEAR(-fr.horizon.c / fr.horizon.b - (-fr.horizon.a / fr.horizon.b) * -cam.cx, row_px, 0.5);
}

namespace {
// Mean |offset| of the detected line from the true one at the frame's centre column, pixels,
// over views of a scene; misses count as `miss_px`.
double mean_offset_px(ghld::GhldParams params, SceneParams sc, int views, double miss_px) {
  const CameraModel cam = test::test_camera();
  params.min_confidence = 0;
  ghld::GhldDetector det(params);
  double sum = 0;
  for (int i = 0; i < views; ++i) {
    sc.seed = 60 + uint64_t(i);
    const Attitude truth{-20.0 + 8.0 * i, -4.0 + 1.5 * i};
    const RenderedFrame fr = render_forward(cam, truth, 20.0 * i, {0, 0}, sc);
    const Detection d = det.detect(fr.bgr);
    const cv::Point2d c(cam.cx, cam.cy);
    sum +=
        (d.has_horizon || d.candidate) ? std::fabs(d.line.signed_distance(c) - fr.horizon.signed_distance(c)) : miss_px;
  }
  return sum / views;
}
}  // namespace

// In thick haze the edge lies where the ground's contrast returns, tens of pixels below the
// horizon; the Koschmieder fit of the haze's profile moves the line up to the horizon.
TEST(Haze, TheHazeProfileMovesTheLineUpToTheHorizon) {
  SceneParams haze;
  haze.visibility_m = 1200;
  ghld::GhldParams without = ghld::GhldParams::tuned();
  without.haze.enabled = false;
  const double before = mean_offset_px(without, haze, 8, 100),
               after = mean_offset_px(ghld::GhldParams::tuned(), haze, 8, 100);
  EXPECT_LT(after, 0.6 * before) << "mean offset " << before << " px without the haze fit, " << after << " with it";
  // Clear air: a sharp edge stays where it is.
  SceneParams clear = test::clean_scene();
  EXPECT_LT(mean_offset_px(ghld::GhldParams::tuned(), clear, 6, 100), 1.0);
}

// Thick haze: the sky component is found on the dehazed frame and the line placed by the haze's
// profile, and the haze model's confidence lets it be reported. Clear frames never take that
// pass, so their lines stay as they were.
TEST(Haze, ThickHazeIsReportedThroughTheDehazedPass) {
  const CameraModel cam = test::test_camera();
  ghld::GhldParams off = ghld::GhldParams::tuned();
  off.auto_dehaze = false;
  ghld::GhldDetector with(ghld::GhldParams::tuned()), without(off);
  auto right = [&](const Detection& d, const RenderedFrame& fr, double roll_deg) {
    const cv::Point2d c(cam.cx, cam.cy);
    return d.has_horizon && roll_error_deg(attitude_from_line(d.line, cam).roll_deg, roll_deg) < 2.0 &&
           std::fabs(d.line.signed_distance(c) - fr.horizon.signed_distance(c)) < 0.05 * cam.size.height;
  };
  int right_with = 0, wrong_with = 0, right_without = 0, placed = 0;
  for (int i = 0; i < 10; ++i) {
    SceneParams sc;
    sc.visibility_m = 1200;
    sc.seed = 300 + uint64_t(i);
    const Attitude truth{-30.0 + 6.0 * i, -4.0 + 1.0 * i};
    const RenderedFrame fr = render_forward(cam, truth, 36.0 * i, {0, 0}, sc);
    const Detection d = with.detect(fr.bgr);
    right_with += right(d, fr, truth.roll_deg);
    wrong_with += d.has_horizon && !right(d, fr, truth.roll_deg);
    placed += d.evidence.haze_placed;
    right_without += right(without.detect(fr.bgr), fr, truth.roll_deg);
  }
  EXPECT_GE(right_with, 7) << placed << " placed in haze";
  EXPECT_LE(wrong_with, 1);
  EXPECT_GE(placed, 7);
  EXPECT_LT(right_without, right_with) << right_without << " right without the dehazed pass";
  for (int i = 0; i < 4; ++i) {
    SceneParams clear = test::clean_scene();
    clear.seed = 320 + uint64_t(i);
    const cv::Mat img = render_forward(cam, {-20.0 + 12.0 * i, 3.0 - 2.0 * i}, 0, {0, 0}, clear).bgr;
    const Detection a = with.detect(img), b = without.detect(img);
    EXPECT_FALSE(a.evidence.haze_placed);
    EXPECT_EQ(a.has_horizon, b.has_horizon);
    EXPECT_DOUBLE_EQ(a.line.c, b.line.c);
    EXPECT_DOUBLE_EQ(a.confidence, b.confidence);
  }
}

// An underexposed frame: every grey-level difference shrinks and the sky merges with the ground,
// unless the frame is scaled up first (ExposureParams).
TEST(Exposure, DarkFramesAreScaledBeforeSegmentation) {
  const CameraModel cam = test::test_camera();
  ghld::GhldParams fixed = ghld::GhldParams::tuned();
  fixed.exposure.dark_level = 0;
  ghld::GhldDetector gained(ghld::GhldParams::tuned()), plain(fixed);
  int found_gained = 0, found_plain = 0;
  for (int i = 0; i < 8; ++i) {
    SceneParams sc;
    sc.brightness = 0.2;
    sc.noise_sigma = 2;
    sc.seed = 80 + uint64_t(i);
    const Attitude truth{-30.0 + 8.0 * i, -5.0 + 1.5 * i};
    const cv::Mat img = render_forward(cam, truth, 0, {0, 0}, sc).bgr;
    const auto right = [&](const Detection& d) {
      return d.has_horizon && roll_error_deg(attitude_from_line(d.line, cam).roll_deg, truth.roll_deg) < 1.0;
    };
    found_gained += right(gained.detect(img));
    found_plain += right(plain.detect(img));
  }
  EXPECT_GE(found_gained, 7);
  EXPECT_LT(found_plain, found_gained);
}

// Overcast (SceneParams::overcast): a stratus deck overhead is warmer than a clear sky's zenith
// and far more even, and the moist air under it still warms the sky toward the horizon; the sky
// stays colder than the ground.
TEST(Thermal, AnOvercastSkyIsWarmerAndMoreEvenThanAClearOne) {
  const CameraModel cam = test::test_camera();
  SceneParams clear = thermal_scene(Surface::kLand, 5), overcast = clear;
  overcast.overcast = true;
  const Attitude nose_up{0, 12};  // the horizon low in the frame, a tall sky above it
  const RenderedFrame c = render_forward(cam, nose_up, 0, {0, 0}, clear);
  const RenderedFrame o = render_forward(cam, nose_up, 0, {0, 0}, overcast);
  const auto sky_stats = [](const RenderedFrame& f, double& top, double& low, double& ground) {
    cv::Mat counts;
    f.raw16.convertTo(counts, CV_64F);
    top = cv::mean(counts.row(2))[0];
    int y = 0;  // the last sky row at the frame's middle column
    while (y + 1 < f.sky_mask.rows && f.sky_mask.at<uint8_t>(y + 1, f.sky_mask.cols / 2)) ++y;
    low = cv::mean(counts.row(std::max(0, y - 3)))[0];
    ground = cv::mean(counts, ~f.sky_mask)[0];
  };
  double c_top, c_low, c_ground, o_top, o_low, o_ground;
  sky_stats(c, c_top, c_low, c_ground);
  sky_stats(o, o_top, o_low, o_ground);
  EXPECT_GT(o_top, c_top + 100) << "the deck is warmer than a clear sky up there";
  EXPECT_LT(o_low - o_top, 0.5 * (c_low - c_top)) << "and more even";
  EXPECT_GT(o_low, o_top) << "the air under the deck warms the sky toward the horizon";
  EXPECT_LT(o_low, o_ground) << "the sky stays colder than the ground";
}

// The cold sky is what the warm ground is not, but only where it connects to the sky: looking
// down at thin skies, fields beyond the warm ground's component (nearer, other temperatures) are
// cut off from the sky by it and stay out of the mask, which is one connected region.
TEST(Thermal, TheColdSkysMaskTakesNoFieldsBeyondTheWarmGround) {
  test::TempDir dir("thermal_thin");
  SimOptions o;
  o.frames = 30;
  o.seed = o.scene.seed = 541;  // as `horizon simulate --seed` sets them
  o.scene.thermal = true;
  o.views = Views::kThinSky;
  const auto rows = simulate_dataset(dir.path.string(), o);
  auto det = make_detector({});
  int dark = 0, in_pieces = 0;
  cv::Mat labels;
  for (const auto& r : rows) {
    const Detection d = det->detect(read_image_bgr8((dir.path / "images" / r.filename).string()));
    if (!d.sky_darker || d.sky_mask.empty()) continue;
    ++dark;
    in_pieces += cv::connectedComponents(d.sky_mask, labels, 4) > 2;  // the background and one region
  }
  std::printf("thin thermal skies: %d masks of the cold sky, %d in pieces\n", dark, in_pieces);
  EXPECT_GE(dark, 20);
  EXPECT_EQ(in_pieces, 0);
}

namespace {
// Renders `o` into a temporary folder and gives each frame's truth and 8-bit image to `f`.
template <typename F>
void on_frames(const SimOptions& o, F f) {
  test::TempDir dir("thermal_ab");
  for (const auto& r : simulate_dataset(dir.path.string(), o))
    f(r, read_image_bgr8((dir.path / "images" / r.filename).string()));
}

// Gives each frame's truth, both detectors' results and the frame's size to `f`: a step switched
// on and off over the same views.
template <typename F>
void on_both(const SimOptions& o, ghld::GhldDetector& with, ghld::GhldDetector& without, F f) {
  on_frames(o, [&](const SimTruth& r, const cv::Mat& bgr) { f(r, with.detect(bgr), without.detect(bgr), bgr.size()); });
}

// Lines reported by the default detector over the thermal views `o`, those that pass, and those
// refused for a sky side uneven along them.
struct Tally {
  int pass = 0, wrong = 0, uneven = 0;
};
Tally tally_thermal(const SimOptions& o) {
  const ghld::GhldParams p = ghld::GhldParams::tuned();
  ghld::GhldDetector det(p);
  Tally t;
  on_frames(o, [&](const SimTruth& r, const cv::Mat& bgr) {
    const Detection d = det.detect(bgr);
    const bool reported = d.has_horizon && d.confidence >= p.min_confidence;
    const bool pass = r.has_horizon && line_errors(d.line, r.horizon, bgr.size()).pass;
    t.pass += reported && pass;
    t.wrong += reported && !pass;
    t.uneven += d.reason_code == Reason::kUnevenSky;
  });
  return t;
}

// Thermal views as `horizon simulate DIR --thermal --frames N --seed S` renders them.
SimOptions thermal_views(int frames, uint64_t seed, Views views) {
  SimOptions o;
  o.frames = frames;
  o.seed = o.scene.seed = seed;  // as `horizon simulate --seed` sets them
  o.scene.thermal = true;
  o.views = views;
  return o;
}

// Lines reported (confidence ≥ min_confidence) over the views `o` that pass and that fail, with
// and without a step: `with` and `without` detect the same frames.
struct Compared {
  int pass_with = 0, pass_without = 0, wrong_with = 0, wrong_without = 0;
};
Compared compare_reported(const SimOptions& o, ghld::GhldDetector& with, ghld::GhldDetector& without,
                          double min_confidence) {
  Compared c;
  on_both(o, with, without, [&](const SimTruth& r, const Detection& a, const Detection& b, cv::Size size) {
    const auto reported = [&](const Detection& d) { return d.has_horizon && d.confidence >= min_confidence; };
    const auto pass = [&](const Detection& d) { return r.has_horizon && line_errors(d.line, r.horizon, size).pass; };
    c.pass_with += reported(a) && pass(a);
    c.pass_without += reported(b) && pass(b);
    c.wrong_with += reported(a) && !pass(a);
    c.wrong_without += reported(b) && !pass(b);
  });
  return c;
}
}  // namespace

// Under an overcast deck the infrared sky is even and nearly as warm as the far ground, whose
// pieces along the horizon the warm ground's complement takes in: the line is ragged and scored
// low. Where the sky hardly warms toward the line (GhldParams::even_sky_ramp), the mask is also
// split from the ground by seeded growing, and most overcast views pass; clear skies, which warm
// steeply toward the horizon, lose no line to it.
TEST(Thermal, UnderAnOvercastSkyTheMaskIsSplitFromTheGround) {
  ghld::GhldParams with = ghld::GhldParams::tuned(), without = with;
  without.even_sky_ramp = 0;
  ghld::GhldDetector det_with(with), det_without(without);
  for (const bool overcast : {true, false}) {
    SimOptions o;
    o.frames = 30;
    o.seed = o.scene.seed = overcast ? 907 : 908;  // as `horizon simulate --seed` sets them
    o.scene.thermal = true;
    o.scene.overcast = overcast;
    int pass_with = 0, pass_without = 0, wrong_with = 0, wrong_without = 0;
    on_both(o, det_with, det_without, [&](const SimTruth& r, const Detection& a, const Detection& b, cv::Size size) {
      const auto pass = [&](const Detection& d) { return line_errors(d.line, r.horizon, size).pass; };
      pass_with += a.has_horizon && pass(a);
      pass_without += b.has_horizon && pass(b);
      wrong_with += a.has_horizon && !pass(a);
      wrong_without += b.has_horizon && !pass(b);
    });
    std::printf("thermal, %s: %d and %d of 30 pass with and without the split, %d and %d wrong\n",
                overcast ? "overcast" : "clear", pass_with, pass_without, wrong_with, wrong_without);
    if (overcast) {
      EXPECT_GE(pass_with, 24);
      EXPECT_LT(pass_without, pass_with);
    } else {
      EXPECT_GE(pass_with, pass_without);
    }
    EXPECT_LE(wrong_with, wrong_without);
  }
  ghld::GhldParams bad = with;
  for (double r : {-0.1, 1.5, std::nan("")}) {
    bad.even_sky_ramp = r;
    EXPECT_THROW(ghld::GhldDetector{bad}, Error) << r;
  }
}

// A cold sky's radiance depends on the elevation only, so along the horizon it is even; a cool
// field seen from above varies along its boundary as much as across it. Where the dark side
// hardly rises toward the line (GhldParams::even_sky_ramp) and varies along it
// (GhldParams::max_sky_unevenness), the line is a candidate (Reason::kUnevenSky): thermal views of
// the ground alone report fewer lines, and views of the horizon, clear or overcast, lose none.
TEST(Thermal, AFieldThatVariesAlongItsEdgeIsNotAnEvenSky) {
  ghld::GhldParams with = ghld::GhldParams::tuned(), without = with;
  without.max_sky_unevenness = 0;
  ghld::GhldDetector det_with(with), det_without(without);
  struct Set {
    uint64_t seed;
    bool overcast;
    Views views;
  };
  for (const Set& s : {Set{941, false, Views::kNoHorizon}, Set{942, true, Views::kNoHorizon},
                       Set{943, true, Views::kRandom}, Set{944, false, Views::kThinSky}}) {
    SimOptions o;
    o.frames = 40;
    o.seed = o.scene.seed = s.seed;  // as `horizon simulate --seed` sets them
    o.scene.thermal = true;
    o.scene.overcast = s.overcast;
    o.views = s.views;
    int reported_with = 0, reported_without = 0, pass_with = 0, pass_without = 0, refused = 0;
    on_both(o, det_with, det_without, [&](const SimTruth& r, const Detection& a, const Detection& b, cv::Size size) {
      const auto reported = [&](const Detection& d) { return d.has_horizon && d.confidence >= with.min_confidence; };
      const auto pass = [&](const Detection& d) {
        return reported(d) && r.has_horizon && line_errors(d.line, r.horizon, size).pass;
      };
      reported_with += reported(a);
      reported_without += reported(b);
      pass_with += pass(a);
      pass_without += pass(b);
      if (a.reason_code == Reason::kUnevenSky) {
        ++refused;
        EXPECT_TRUE(a.candidate && !a.has_horizon && a.sky_darker) << r.filename;
        EXPECT_NE(a.reason.find("not an even sky"), std::string::npos) << a.reason;
      }
    });
    std::printf("thermal seed %d: %d and %d lines reported with and without, %d and %d pass, %d refused\n", int(s.seed),
                reported_with, reported_without, pass_with, pass_without, refused);
    // A refused line leaves room for the coldest component's (GhldParams::cold_rival_sky), so
    // the views of the horizon may gain lines, but no wrong ones.
    EXPECT_GE(pass_with, pass_without);
    EXPECT_LE(reported_with - pass_with, reported_without - pass_without);
    if (s.views == Views::kNoHorizon) { EXPECT_LE(reported_with, reported_without - 4); }
  }
  ghld::GhldParams bad = with;
  for (double u : {-0.01, 1.5, std::nan("")}) {
    bad.max_sky_unevenness = u;
    EXPECT_THROW(ghld::GhldDetector{bad}, Error) << u;
  }
}

// Under a narrow lens a clear sky's warming toward the horizon fills much of the frame, and the
// segmentation cuts it into bands along the horizon: with the horizon low in the frame the warm
// side the cascade picks may be such a band, and the line lies in the sky. The warmest border
// component tried as the ground (GhldParams::warm_band_max_angle_deg) places more of those lines
// at the horizon; at the renderer's usual lens nothing changes.
TEST(Thermal, UnderANarrowLensTheSkysWarmBandsAreNotTheGround) {
  ghld::GhldParams with = ghld::GhldParams::tuned(), without = with;
  without.warm_band_max_angle_deg = 0;
  ghld::GhldDetector det_with(with), det_without(without);
  for (const double hfov_deg : {40.0, 73.3}) {
    SimOptions o;
    o.frames = hfov_deg < 50 ? 100 : 40;
    o.seed = o.scene.seed = 973;  // as `horizon simulate --seed` sets them
    o.hfov_deg = hfov_deg;
    o.scene.thermal = true;
    int pass_with = 0, pass_without = 0, wrong_with = 0, wrong_without = 0;
    on_both(o, det_with, det_without, [&](const SimTruth& r, const Detection& a, const Detection& b, cv::Size size) {
      if (!r.has_horizon) return;
      const auto reported = [&](const Detection& d) { return d.has_horizon && d.confidence >= with.min_confidence; };
      const auto pass = [&](const Detection& d) { return line_errors(d.line, r.horizon, size).pass; };
      pass_with += reported(a) && pass(a);
      pass_without += reported(b) && pass(b);
      wrong_with += reported(a) && !pass(a);
      wrong_without += reported(b) && !pass(b);
    });
    std::printf("thermal, hfov %.1f°: %d and %d pass with and without, %d and %d wrong\n", hfov_deg, pass_with,
                pass_without, wrong_with, wrong_without);
    if (hfov_deg < 50) {
      EXPECT_GE(pass_with, pass_without + 2);
      EXPECT_LE(wrong_with, wrong_without);
    } else {
      EXPECT_EQ(pass_with, pass_without);
      EXPECT_EQ(wrong_with, wrong_without);
    }
  }
  ghld::GhldParams bad = with;
  for (double a : {-1.0, 90.0, std::nan("")}) {
    bad.warm_band_max_angle_deg = a;
    EXPECT_THROW(ghld::GhldDetector{bad}, Error) << a;
  }
}

// Of two lines of a cold sky (the overcast split from the ground, the warmer ground under a
// narrow lens), the one the final checks let stand is kept: a first line they would refuse (in a
// grey frame its sky below it, or a sky side uneven along it) gives way to an alternative they let
// stand, however confident the first. Under an overcast deck such first lines are common.
TEST(Thermal, ALineTheFinalChecksWouldRefuseGivesWayToOneTheyLetStand) {
  SimOptions o;
  o.frames = 90;
  o.seed = o.scene.seed = 1020;  // as `horizon simulate --seed` sets them
  o.scene.thermal = true;
  o.scene.overcast = true;
  const Tally t = tally_thermal(o);
  std::printf("thermal, overcast: %d of 90 pass, %d wrong, %d refused as uneven\n", t.pass, t.wrong, t.uneven);
  EXPECT_GE(t.pass, 80);
  EXPECT_EQ(t.wrong, 0);
  EXPECT_LE(t.uneven, 1);
}

// Under a narrow lens the horizon often lies near the frame's edge, and the sky's warming toward
// it fills much of the frame. The dark-sky model (ConfidenceParams::dark), fitted with such views
// among its training sets, stands behind most of those horizons and few of the lines in the sky.
TEST(Thermal, UnderANarrowLensTheDarkModelStandsBehindTheHorizonAtTheEdge) {
  SimOptions o;
  o.frames = 60;
  o.seed = o.scene.seed = 1031;  // as `horizon simulate --seed` sets them
  o.hfov_deg = 40;
  o.scene.thermal = true;
  const Tally t = tally_thermal(o);
  std::printf("thermal, hfov 40°: %d of 60 pass, %d wrong\n", t.pass, t.wrong);
  // The bounds leave room for the few frames on which GCC's and Clang's rounding differ.
  EXPECT_GE(t.pass, 44);
  EXPECT_LE(t.wrong, 4);
}

// A thin cold sky is a gradient that the segmentation cuts into bands of a few per cent of the
// frame, so that the cascade keeps a cool field of a tenth of the frame or more as the sky, and
// its line is refused or weak. Growing the coldest border component instead
// (GhldParams::cold_rival_sky), where the first line would not be reported, finds many more of
// those horizons, at one or two more wrong lines; where no horizon shows, the views stay
// abstained.
TEST(Thermal, AThinColdSkyBehindACoolFieldIsFound) {
  ghld::GhldParams with = ghld::GhldParams::tuned(), without = with;
  with.band = without.band = SpectralBand::kThermal;  // as the renderer's camera file says
  without.cold_rival_sky = false;
  ghld::GhldDetector det_with(with), det_without(without);
  struct Case {
    Views views;
    Surface surface;
    uint64_t seed;
    int min_gain, max_more_wrong;
  };
  // Over the sea much of the gain is on first lines that stand but are under min_confidence, so
  // its bound fails where only refused first lines are replaced.
  for (const Case& c :
       {Case{Views::kThinSky, Surface::kLand, 1101, 12, 1}, Case{Views::kThinSky, Surface::kSea, 1103, 30, 2},
        Case{Views::kNoHorizon, Surface::kLand, 1102, 0, 1}}) {
    SimOptions o = thermal_views(80, c.seed, c.views);
    o.scene.surface = c.surface;
    const auto [pass_with, pass_without, wrong_with, wrong_without] =
        compare_reported(o, det_with, det_without, with.min_confidence);
    std::printf("thermal, %s, %s: %d and %d pass with and without, %d and %d wrong\n",
                c.views == Views::kThinSky ? "thin sky" : "no horizon", surface_name(c.surface), pass_with,
                pass_without, wrong_with, wrong_without);
    if (c.views == Views::kThinSky) {
      EXPECT_GE(pass_with, pass_without + c.min_gain);
      EXPECT_LE(wrong_with, wrong_without + c.max_more_wrong);
    } else {
      EXPECT_EQ(pass_with, 0);
      EXPECT_LE(wrong_with, wrong_without + c.max_more_wrong);  // no horizon: every line is wrong
    }
  }
}

// A clear cold sky is far colder than any ground, and a cool field barely colder than the frame:
// where the cold component the cascade chose lies less than GhldParams::cool_field_share of the
// way from the frame's mean level to its colder rival's, the rival is tried even though the
// first line would be reported, and a line of it that would be reported replaces the field's
// edge. Over thin skies (the field often wins on size there) it turns wrong lines into horizons;
// under clouds, which are colder than the ground, and where no horizon shows, nothing gets worse.
TEST(Thermal, ACoolFieldsConfidentEdgeGivesWayToTheColderSky) {
  ghld::GhldParams with = ghld::GhldParams::tuned(), without = with;
  with.band = without.band = SpectralBand::kThermal;  // as the renderer's camera file says
  without.cool_field_share = 0;
  ghld::GhldDetector det_with(with), det_without(without);
  struct Case {
    Views views;
    double cloud_cover;
    uint64_t seed;
    int min_gain, min_fewer_wrong;
  };
  for (const Case& c : {Case{Views::kThinSky, 0.35, 1160, 1, 1}, Case{Views::kThinSky, 0.7, 1161, 1, 1},
                        Case{Views::kRandom, 0.8, 1162, 0, 0}, Case{Views::kNoHorizon, 0.35, 1163, 0, 0}}) {
    SimOptions o = thermal_views(80, c.seed, c.views);
    o.scene.cloud_cover = c.cloud_cover;
    const auto [pass_with, pass_without, wrong_with, wrong_without] =
        compare_reported(o, det_with, det_without, with.min_confidence);
    std::printf("thermal, views %d, clouds %.2f: %d and %d pass with and without, %d and %d wrong\n", int(c.views),
                c.cloud_cover, pass_with, pass_without, wrong_with, wrong_without);
    EXPECT_GE(pass_with, pass_without + c.min_gain);
    EXPECT_LE(wrong_with, wrong_without - c.min_fewer_wrong);
  }
  ghld::GhldParams bad = with;
  for (double s : {-0.1, 1.0, std::nan("")}) {
    bad.cool_field_share = s;
    EXPECT_THROW(ghld::GhldDetector{bad}, Error) << s;
  }
}

// A thin sky with the sun in it: the glare fills most of the sliver, so the clipped points
// outnumber the rest, yet they stretch over a glare's part of the line, not over all of it as an
// overexposed sky's do (EdgeRefineParams::glare_max_span_fraction). Here the boundary is the
// last 150 px of the frame's width, over a bright far ground that the glare clips deep under the
// horizon.
TEST(GlareEdge, AGlarePocketFillingAThinSkyIsStillCut) {
  GlareFrame f = glare_frame({400, kGlareHorizonY - 10}, 800, 14, 200);
  f.boundary.erase(std::remove_if(f.boundary.begin(), f.boundary.end(), [](auto& q) { return q.x < 330; }),
                   f.boundary.end());
  ASSERT_GT(f.deepest_px, 20.0);
  refine::EdgeRefineParams p = ghld::GhldParams::tuned().edges;
  const GlareLine out = refine_glare(f, p);
  EXPECT_LT(std::fabs(out.below_px), 0.2);
  EXPECT_LT(std::fabs(out.line.angle_deg()), 0.05);
  p.glare_max_span_fraction = 0;  // a clipped majority always kept in: the pocket tilts the line
  const GlareLine kept = refine_glare(f, p);
  EXPECT_GT(std::fabs(kept.line.angle_deg()), 0.1);
  EXPECT_GT(kept.below_px, 0.3);
  for (double s : {-0.1, 1.5, std::nan("")}) {
    p.glare_max_span_fraction = s;
    EXPECT_THROW(p.validate(), Error) << s;
  }
}

// The same over rendered thin skies with the sun in view (its disc, glare and ghosts; fresh
// seeds), daylight views with the sun, and sun-lit views without a horizon: the thin skies' lines
// pass more often and fail less; the random views lose no line, and the views without a
// horizon gain at most one wrong line.
TEST(GlareEdge, ThinSkiesUnderTheSunPassMoreAndFailLess) {
  ghld::GhldParams with = ghld::GhldParams::tuned(), without = with;
  without.edges.glare_max_span_fraction = 0;
  ghld::GhldDetector det_with(with), det_without(without);
  struct Case {
    Views views;
    uint64_t seed;
    int min_gain, min_fewer_wrong;
  };
  for (const Case& c :
       {Case{Views::kThinSky, 1170, 2, 2}, Case{Views::kRandom, 1171, 0, 0}, Case{Views::kNoHorizon, 1172, 0, -1}}) {
    SimOptions o;
    o.frames = 60;
    o.seed = o.scene.seed = c.seed;
    o.scene.sun_in_view = true;
    o.views = c.views;
    const auto [pass_with, pass_without, wrong_with, wrong_without] =
        compare_reported(o, det_with, det_without, with.min_confidence);
    std::printf("sun in view, views %d: %d and %d pass with and without, %d and %d wrong\n", int(c.views), pass_with,
                pass_without, wrong_with, wrong_without);
    EXPECT_GE(pass_with, pass_without + c.min_gain);
    EXPECT_LE(wrong_with, wrong_without - c.min_fewer_wrong);
  }
}

// In haze with the sun in a thin sky the edge's transition is wide and the haze model places the
// line; its knee search turned it toward the glare's fall-off along the horizon. Where the edge
// refinement left a glare pocket out, the line is only moved (HazeHorizonParams::
// glare_stops_knee): fresh hazy thin skies under the sun pass more and fail less, and hazy thin
// skies without the sun, which have no pocket, are the same line for line.
TEST(GlareEdge, AGlarePocketStopsTheHazeModelsTurn) {
  ghld::GhldParams with = ghld::GhldParams::tuned(), without = with;
  without.haze.glare_stops_knee = false;
  ghld::GhldDetector det_with(with), det_without(without);
  for (const bool sun : {true, false}) {
    SimOptions o;
    o.frames = 60;
    o.seed = o.scene.seed = sun ? 1174 : 1175;
    o.scene.sun_in_view = sun;
    o.scene.visibility_m = 5000;
    o.views = Views::kThinSky;
    const auto [pass_with, pass_without, wrong_with, wrong_without] =
        compare_reported(o, det_with, det_without, with.min_confidence);
    std::printf("haze 5 km, thin sky, sun %d: %d and %d pass with and without, %d and %d wrong\n", int(sun), pass_with,
                pass_without, wrong_with, wrong_without);
    if (sun) {
      EXPECT_GE(pass_with, pass_without + 5);
      EXPECT_LE(wrong_with, wrong_without - 5);
    } else {
      EXPECT_EQ(pass_with, pass_without);
      EXPECT_EQ(wrong_with, wrong_without);
    }
  }
}
