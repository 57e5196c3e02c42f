// The renderer's stress views have exact truth: thin skies, views without a horizon, letterbox
// bars with the camera model of the padded frame, an OSD, JPEG frames.
#include "horizon/attitude.hpp"
#include "horizon/eval.hpp"
#include "horizon/sim.hpp"
#include "test_util.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>

using namespace horizon;
namespace fs = std::filesystem;

namespace {
SimOptions small_set(Views views, uint64_t seed) {
  SimOptions o;
  o.frames = 6;
  o.seed = seed;
  o.size = {240, 150};
  o.views = views;
  o.scene.supersample = 1;
  return o;
}

double mask_fraction(const fs::path& root, const SimTruth& t) {
  const cv::Mat m = cv::imread((root / "masks" / "sky" / (fs::path(t.filename).stem().string() + ".png")).string(),
                               cv::IMREAD_GRAYSCALE);
  return double(cv::countNonZero(m)) / double(m.total());
}
}  // namespace

TEST(Sim, ThinSkyViewsLeaveTwoToTenPercentSky) {
  test::TempDir d("thin");
  const auto rows = simulate_dataset(d.path.string(), small_set(Views::kThinSky, 3));
  for (const auto& t : rows) {
    ASSERT_TRUE(t.has_horizon) << t.filename;
    const double f = mask_fraction(d.path, t);
    EXPECT_GE(f, 0.015) << t.filename;  // the mask samples pixel centres: a little slack
    EXPECT_LE(f, 0.105) << t.filename;
  }
}

TEST(Sim, NoHorizonViewsAreGroundOnlyAndSkyOnly) {
  test::TempDir d("nohorizon");
  const auto rows = simulate_dataset(d.path.string(), small_set(Views::kNoHorizon, 4));
  for (const auto& t : rows) {
    EXPECT_FALSE(t.has_horizon) << t.filename;
    EXPECT_EQ(mask_fraction(d.path, t), t.frame % 2 == 0 ? 0.0 : 1.0) << t.filename;
  }
  const auto labels = read_labels((d.path / "label.csv").string());
  for (const auto& l : labels) EXPECT_FALSE(l.has_horizon);
}

// Under a lens that bends the horizon, the views and the labels follow the frame, not the
// pinhole: a fisheye sees a horizon in its corners that the pinhole of the same focal length would
// not, and a thin sky along a curved horizon has a label that is the curve's chord.
TEST(Sim, UnderAFisheyeNoHorizonViewsShowNoHorizonAnywhereInTheFrame) {
  test::TempDir d("fisheye_nohorizon");
  SimOptions o = small_set(Views::kNoHorizon, 7);
  o.frames = 24;
  o.size = {160, 100};
  o.lens = Lens::kFisheye;
  o.hfov_deg = 140;
  const auto rows = simulate_dataset(d.path.string(), o);
  for (const auto& t : rows) {
    EXPECT_FALSE(t.has_horizon) << t.filename;
    EXPECT_EQ(mask_fraction(d.path, t), t.frame % 2 == 0 ? 0.0 : 1.0) << t.filename;
  }
}

namespace {
// The total-least-squares line through the sky mask's edge pixels (sky beside ground).
std::optional<Line> mask_edge_line(const cv::Mat& m) {
  std::vector<cv::Point2d> pts;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      if (!m.at<uint8_t>(y, x)) continue;
      const bool edge = (x > 0 && !m.at<uint8_t>(y, x - 1)) || (x + 1 < m.cols && !m.at<uint8_t>(y, x + 1)) ||
                        (y > 0 && !m.at<uint8_t>(y - 1, x)) || (y + 1 < m.rows && !m.at<uint8_t>(y + 1, x));
      if (edge) pts.emplace_back(x, y);
    }
  if (pts.size() < 2) return std::nullopt;
  cv::Vec4d l;
  cv::fitLine(pts, l, cv::DIST_L2, 0, 0.01, 0.01);
  return Line::through({l[2], l[3]}, {l[2] + l[0], l[3] + l[1]});
}
}  // namespace

TEST(Sim, UnderBendingLensesThinSkyLabelsAreTheChordOfTheSkysEdge) {
  for (Lens lens : {Lens::kWide, Lens::kFisheye}) {
    test::TempDir d("lens_thin");
    SimOptions o = small_set(Views::kThinSky, 8);
    o.size = {320, 200};
    o.lens = lens;
    o.hfov_deg = lens == Lens::kWide ? 95 : 120;
    const auto rows = simulate_dataset(d.path.string(), o);
    const auto labels = read_labels((d.path / "label.csv").string());
    ASSERT_EQ(labels.size(), rows.size());
    for (size_t i = 0; i < rows.size(); ++i) {
      const SimTruth& t = rows[i];
      ASSERT_TRUE(t.has_horizon) << lens_name(lens) << " " << t.filename;
      const double f = mask_fraction(d.path, t);
      EXPECT_GE(f, 0.015) << lens_name(lens) << " " << t.filename;
      EXPECT_LE(f, 0.105) << lens_name(lens) << " " << t.filename;
      const cv::Mat m = cv::imread((d.path / "masks" / "sky" / t.filename).string(), cv::IMREAD_GRAYSCALE);
      const auto edge = mask_edge_line(m);
      ASSERT_TRUE(edge) << t.filename;
      const LineErrors e = line_errors(labels[i].line(m.size()), *edge, m.size());
      EXPECT_LT(e.angle_deg, 1.5) << lens_name(lens) << " " << t.filename;
      EXPECT_LT(e.rho_px, 0.015 * m.rows) << lens_name(lens) << " " << t.filename;
    }
  }
}

TEST(Sim, LetterboxPadsTo16By9AndTheCameraFileDescribesThePaddedFrame) {
  test::TempDir d("letterbox");
  SimOptions o = small_set(Views::kRandom, 5);
  o.letterbox = true;
  o.osd = true;
  o.jpeg_quality = 80;
  const auto rows = simulate_dataset(d.path.string(), o);
  const CameraModel cam = CameraModel::from_yaml((d.path / "camera.yaml").string());
  EXPECT_NEAR(double(cam.size.width) / cam.size.height, 16.0 / 9.0, 0.01);
  EXPECT_EQ(cam.size.height, 150);
  for (const auto& t : rows) {
    ASSERT_EQ(fs::path(t.filename).extension(), ".jpg");
    const cv::Mat img = cv::imread((d.path / "images" / t.filename).string());
    ASSERT_EQ(img.size(), cam.size);
    // The true horizon of the padded frame is the attitude's line under the padded camera.
    const Line expected = dipped_line_from_attitude(t.attitude, cam, horizon_dip_deg(o.scene.altitude_m));
    if (!t.has_horizon) continue;
    const LineErrors e = line_errors(t.horizon, expected, cam.size);
    EXPECT_LT(e.angle_deg, 1e-6);
    EXPECT_LT(e.rho_px, 1e-6);
  }
  // The bars: the first and last columns (pillarbox at 16:10) are one constant colour.
  const cv::Mat img = cv::imread((d.path / "images" / rows[0].filename).string());
  cv::Scalar mean, sd;
  cv::meanStdDev(img.col(0), mean, sd);
  EXPECT_LT(sd[0] + sd[1] + sd[2], 6.0);  // JPEG ringing only
}

TEST(Sim, RandomViewsAreUnchangedByTheNewOptions) {
  // The default set draws the same attitudes as before the stress views existed.
  test::TempDir a("views_a"), b("views_b");
  const auto r1 = simulate_dataset(a.path.string(), small_set(Views::kRandom, 9));
  SimOptions o = small_set(Views::kRandom, 9);
  o.osd = true;  // drawing does not consume the attitude stream
  const auto r2 = simulate_dataset(b.path.string(), o);
  ASSERT_EQ(r1.size(), r2.size());
  for (size_t i = 0; i < r1.size(); ++i) {
    EXPECT_EQ(r1[i].attitude.roll_deg, r2[i].attitude.roll_deg);
    EXPECT_EQ(r1[i].attitude.pitch_deg, r2[i].attitude.pitch_deg);
  }
}

TEST(Sim, SkylineClutterRisesAboveTheHorizonFromLowDownAndHidesTheSky) {
  const CameraModel cam = test::test_camera();
  const Attitude level{0, 0};
  for (Skyline k : {Skyline::kTrees, Skyline::kBuildings, Skyline::kHills}) {
    SceneParams low = test::clean_scene(5);
    low.altitude_m = 2;
    low.skyline = k;
    const RenderedFrame f = render_forward(cam, level, 30, {0, 0}, low);
    // The horizon row (level camera: the middle row) and a few rows above it are partly clutter:
    // not sky in the truth mask, and darker than the sky beside it.
    const int row = cam.size.height / 2 - 3;
    const int sky_px = cv::countNonZero(f.sky_mask.row(row));
    EXPECT_LT(sky_px, cam.size.width) << skyline_name(k);
    EXPECT_GT(cv::countNonZero(f.sky_mask.row(0)), cam.size.width - 1) << skyline_name(k);  // sky high up
    // The true horizon is still the attitude's, whatever stands on it.
    EXPECT_LT(line_errors(f.horizon, line_from_attitude(level, cam), cam.size).angle_deg, 1e-9);
    // From 2 km up the same clutter is far below the line of sight to the horizon.
    SceneParams high = low;
    high.altitude_m = 2000;
    const RenderedFrame h = render_forward(cam, level, 30, {0, 0}, high);
    EXPECT_EQ(cv::countNonZero(h.sky_mask.row(cam.size.height / 2 - 1)), cam.size.width) << skyline_name(k);
  }
}

TEST(Sim, MotionBlurSmearsTheImageButNotTheTruth) {
  const CameraModel cam = test::test_camera();
  SceneParams sharp = test::clean_scene(6), blurred = sharp;
  blurred.motion_blur_px = 8;
  const RenderedFrame a = render_forward(cam, {10, 2}, 30, {0, 0}, sharp);
  const RenderedFrame b = render_forward(cam, {10, 2}, 30, {0, 0}, blurred);
  EXPECT_EQ(cv::countNonZero(a.sky_mask != b.sky_mask), 0);
  auto gradient = [](const cv::Mat& bgr) {
    cv::Mat g, dx;
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    cv::Sobel(g, dx, CV_32F, 1, 1);
    return cv::norm(dx, cv::NORM_L1);
  };
  EXPECT_LT(gradient(b.bgr), 0.7 * gradient(a.bgr));
  SceneParams bad = sharp;
  bad.motion_blur_px = -1;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(Sim, TheSunInViewSaturatesItsDiscAndSpreadsGlareButLeavesTheTruth) {
  const CameraModel cam = test::test_camera();
  for (uint64_t seed : {7, 8, 9}) {
    SceneParams plain = test::clean_scene(seed), sunny = plain;
    sunny.sun_in_view = true;
    const Attitude att{15, 8};
    const RenderedFrame a = render_forward(cam, att, 40, {0, 0}, plain);
    const RenderedFrame b = render_forward(cam, att, 40, {0, 0}, sunny);
    EXPECT_EQ(cv::countNonZero(a.sky_mask != b.sky_mask), 0) << seed;
    EXPECT_LT(line_errors(a.horizon, b.horizon, cam.size).angle_deg, 1e-12) << seed;
    // The disc is white, in the sky, above the horizon by 0.5–20°.
    cv::Mat g;
    cv::cvtColor(b.bgr, g, cv::COLOR_BGR2GRAY);
    cv::Point sun;
    cv::minMaxLoc(g, nullptr, nullptr, nullptr, &sun);
    EXPECT_GE(g.at<uint8_t>(sun), 250) << seed;
    EXPECT_EQ(b.sky_mask.at<uint8_t>(sun), 255) << seed;
    const double above_px = b.horizon.signed_distance(sun);
    EXPECT_GT(above_px, 0.4 * cam.fx * kRadPerDeg) << seed;
    EXPECT_LT(above_px, 1.2 * cam.fx * std::tan(20 * kRadPerDeg)) << seed;
    // The glare adds light, most near the sun: on the ground too.
    cv::Mat lift;
    cv::subtract(b.bgr, a.bgr, lift, cv::noArray(), CV_32FC3);
    EXPECT_GE(cv::mean(lift)[1], 1.0) << seed;
    cv::Mat ground_lift;
    cv::extractChannel(lift, ground_lift, 1);
    double nearest = 1e9, lift_there = 0;
    for (int y = 0; y < cam.size.height; y += 2)
      for (int x = 0; x < cam.size.width; x += 2)
        if (b.sky_mask.at<uint8_t>(y, x) == 0 && cv::norm(cv::Point(x, y) - sun) < nearest)
          nearest = cv::norm(cv::Point(x, y) - sun), lift_there = ground_lift.at<float>(y, x);
    EXPECT_GT(lift_there, 5.0) << seed << ": the ground beside the sun, " << nearest << " px from it";
  }
  SceneParams thermal = test::clean_scene();
  thermal.thermal = thermal.sun_in_view = true;
  EXPECT_THROW(thermal.validate(), Error);
}

TEST(Sim, ALensThatFoldsOverIsRefusedBeforeAnythingIsWritten) {
  // The wide lens's fixed distortion (k1 = -0.3, k2 = 0.1) folds over at a 120° field of view:
  // no ray for part of the frame. The set is refused with the reason, and no folder is made.
  test::TempDir d("folded");
  SimOptions o = small_set(Views::kRandom, 2);
  o.lens = Lens::kWide;
  o.hfov_deg = 120;
  const fs::path out = d.path / "set";
  try {
    simulate_dataset(out.string(), o);
    ADD_FAILURE() << "a folding lens was rendered";
  } catch (const Error& e) { EXPECT_NE(std::string(e.what()).find("folds over"), std::string::npos) << e.what(); }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_THROW(simulate_flight((d.path / "flight").string(), FlightOptions{}, o), Error);
  EXPECT_FALSE(fs::exists(d.path / "flight"));
  o.hfov_deg = 90;  // the same lens at 90° inverts over the frame
  EXPECT_NO_THROW(simulated_camera(o.size, o.hfov_deg, o.lens));
}

namespace {
// The pixels an OSD changed in each frame: `osd` against `plain`, the same frames without it.
std::vector<cv::Mat> osd_pixels(const fs::path& osd, const fs::path& plain, const std::vector<SimTruth>& rows) {
  std::vector<cv::Mat> out;
  for (const auto& t : rows) {
    cv::Mat a = cv::imread((osd / "images" / t.filename).string(), cv::IMREAD_GRAYSCALE), d;
    const cv::Mat b = cv::imread((plain / "images" / t.filename).string(), cv::IMREAD_GRAYSCALE);
    cv::absdiff(a, b, d);
    out.push_back(d > 40);
  }
  return out;
}

double overlap(const cv::Mat& a, const cv::Mat& b) {  // intersection over union of two masks
  return double(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}
}  // namespace

// A real OSD stays put over a video while its readouts change: a flight's OSD keeps one layout
// from the first frame to the last, and only its digits move (the clock turns a second in 45
// frames at 30 fps). Random views draw a layout each. A letterboxed flight pads every frame to
// 16:9 and its camera file describes the padded frame.
TEST(Sim, AFlightsOsdKeepsItsLayoutWhileItsReadoutsChange) {
  test::TempDir d("flight_osd");
  SimOptions o = small_set(Views::kRandom, 21);
  o.size = {480, 300};
  FlightOptions f;
  f.frames = 45;
  f.seed = 21;
  const auto plain = simulate_flight((d.path / "plain").string(), f, o);
  o.osd = true;
  const auto rows = simulate_flight((d.path / "osd").string(), f, o);
  const auto px = osd_pixels(d.path / "osd", d.path / "plain", rows);
  for (size_t i = 0; i < px.size(); ++i) EXPECT_GT(cv::countNonZero(px[i]), int(0.003 * px[i].total())) << i;
  const double first_last = overlap(px.front(), px.back());
  EXPECT_GT(first_last, 0.75);
  EXPECT_LT(first_last, 1.0);  // the clock and the battery moved
  // Random views with an OSD: a layout per frame.
  SimOptions r = small_set(Views::kRandom, 21);
  r.size = {480, 300};
  r.frames = 2;
  const auto views = simulate_dataset((d.path / "views_plain").string(), r);
  r.osd = true;
  simulate_dataset((d.path / "views_osd").string(), r);
  const auto vpx = osd_pixels(d.path / "views_osd", d.path / "views_plain", views);
  const double two_views = overlap(vpx[0], vpx[1]);
  std::printf("OSD pixels shared: a flight's first and last frames %.2f, two random views %.2f\n", first_last,
              two_views);
  EXPECT_LT(two_views, 0.5);
  // Letterboxed: the truth of the padded frame is the plain flight's line moved by the bar.
  o.letterbox = true;
  const auto boxed = simulate_flight((d.path / "boxed").string(), f, o);
  const CameraModel cam = CameraModel::from_yaml((d.path / "boxed" / "camera.yaml").string());
  EXPECT_NEAR(double(cam.size.width) / cam.size.height, 16.0 / 9.0, 0.01);
  const double bar = cam.cx - CameraModel::from_yaml((d.path / "plain" / "camera.yaml").string()).cx;
  EXPECT_GT(bar, 0);
  for (size_t i = 0; i < boxed.size(); ++i) {
    ASSERT_EQ(cv::imread((d.path / "boxed" / "images" / boxed[i].filename).string()).size(), cam.size);
    ASSERT_EQ(boxed[i].has_horizon, plain[i].has_horizon);
    if (!boxed[i].has_horizon) continue;
    const LineErrors e = line_errors(boxed[i].horizon, plain[i].horizon.mapped(1.0, bar, 1.0, 0.0), cam.size);
    EXPECT_LT(e.angle_deg, 1e-6) << i;
    EXPECT_LT(e.rho_px, 1e-6) << i;
  }
}
