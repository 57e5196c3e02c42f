// Lines in the image: construction, orientation, clipping, areas, resolution maps.
#include "geometry/horizon_curve.hpp"
#include "geometry/line_fit.hpp"
#include "horizon/attitude.hpp"
#include "horizon/types.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <random>

using namespace horizon;

TEST(Line, ThroughAndAngle) {
  const Line l = Line::through({0, 0}, {10, 10});
  EXPECT_NEAR(l.angle_deg(), 45, 1e-12);
  EXPECT_NEAR(l.signed_distance({5, 5}), 0, 1e-12);
  EXPECT_NEAR(Line::through({0, 5}, {10, 5}).angle_deg(), 0, 1e-12);
  EXPECT_NEAR(Line::through({3, 0}, {3, 10}).angle_deg(), 90, 1e-12);
  EXPECT_TRUE(l.valid());
  EXPECT_FALSE(Line::through({1, 1}, {1, 1}).valid());
}

TEST(Line, OrientationTowardSky) {
  const Line l = Line::through({0, 50}, {100, 50}).oriented_toward({0, 0});
  EXPECT_GT(l.signed_distance({50, 10}), 0);
  EXPECT_LT(l.signed_distance({50, 90}), 0);
  EXPECT_NEAR(l.flipped().signed_distance({50, 10}), -l.signed_distance({50, 10}), 1e-12);
}

TEST(Line, ClipToImage) {
  cv::Point2d p1, p2;
  ASSERT_TRUE(clip_to_image(Line::through({0, 10}, {1, 10}), {100, 50}, p1, p2));
  EXPECT_NEAR(p1.x, 0, 1e-9);
  EXPECT_NEAR(p2.x, 99, 1e-9);
  EXPECT_NEAR(p1.y, 10, 1e-9);
  ASSERT_TRUE(clip_to_image(Line::through({0, 0}, {99, 49}), {100, 50}, p1, p2));  // corner to corner
  EXPECT_NEAR(cv::norm(p2 - p1), std::hypot(99, 49), 1e-9);
  EXPECT_FALSE(clip_to_image(Line::through({0, 80}, {1, 80}), {100, 50}, p1, p2));  // misses
}

TEST(Line, MappedBetweenResolutions) {
  // Processing at half size: x_in = 2·x_p + 0.5 (pixel-centre origin).
  const Line lp = Line::through({10, 20}, {30, 25});
  const Line li = lp.mapped(2, 0.5, 2, 0.5);
  EXPECT_NEAR(li.signed_distance({2 * 10 + 0.5, 2 * 20 + 0.5}), 0, 1e-9);
  EXPECT_NEAR(li.signed_distance({2 * 30 + 0.5, 2 * 25 + 0.5}), 0, 1e-9);
  EXPECT_NEAR(li.angle_deg(), lp.angle_deg(), 1e-9);
}

TEST(Line, AreaOnPositiveSide) {
  const cv::Size s(100, 50);
  const Line mid = Line::through({0, 24.5}, {1, 24.5}).oriented_toward({0, 0});
  EXPECT_NEAR(area_on_positive_side(mid, s), 2500, 1e-9);
  EXPECT_NEAR(area_on_positive_side(mid.flipped(), s), 2500, 1e-9);
  const Line diag = Line::through({-0.5, -0.5}, {99.5, 49.5});
  EXPECT_NEAR(area_on_positive_side(diag, s) + area_on_positive_side(diag.flipped(), s), 5000, 1e-6);
  EXPECT_NEAR(area_on_positive_side(diag, s), 2500, 1e-6);
}

TEST(Line, SkyBySideCountsEverySample) {
  // The per-row bisection must count exactly what testing every grid sample counts: lines of
  // every direction (axis-parallel ones included, a = 0 and b = 0), lines through sample points
  // (distance exactly 0: negative side), lines outside the image, masks below and above 128 px
  // (grid step 1 and > 1), odd sizes.
  cv::RNG rng(17);
  for (const cv::Size size :
       {cv::Size(160, 100), cv::Size(97, 61), cv::Size(480, 300), cv::Size(1, 7), cv::Size(300, 1000)}) {
    cv::Mat mask(size, CV_8U, cv::Scalar(0));
    for (int i = 0; i < 40; ++i)
      cv::circle(mask, {rng.uniform(0, size.width), rng.uniform(0, size.height)}, rng.uniform(1, 40), cv::Scalar(255),
                 cv::FILLED);
    std::vector<Line> lines = {Line::through({0, 20}, {10, 20}),      Line::through({12, 0}, {12, 10}),
                               Line::through({0, 0}, {8, 8}),         Line::through({5, 0}, {0, 5}),
                               Line::through({-50, -10}, {-40, -90}), Line::through({0, 1e6}, {1, 1e6})};
    for (int i = 0; i < 200; ++i)
      lines.push_back(Line::from_angle_point(
          rng.uniform(-CV_PI, CV_PI), {rng.uniform(-10.0, size.width + 10.0), rng.uniform(-10.0, size.height + 10.0)}));
    const int step = std::max(1, std::min(size.width, size.height) / 64);
    for (const Line& l : lines) {
      long long pn = 0, ps = 0, nn = 0, ns = 0;
      for (int y = 0; y < size.height; y += step)
        for (int x = 0; x < size.width; x += step) {
          const bool sky = mask.at<uint8_t>(y, x) != 0;
          if (l.signed_distance({double(x), double(y)}) > 0) {
            ++pn;
            ps += sky;
          } else {
            ++nn;
            ns += sky;
          }
        }
      const SkyBySide f = sky_by_side(l, mask);
      EXPECT_EQ(f.positive, pn ? double(ps) / double(pn) : 0) << size << " " << l.a << " " << l.b << " " << l.c;
      EXPECT_EQ(f.negative, nn ? double(ns) / double(nn) : 0) << size << " " << l.a << " " << l.b << " " << l.c;
    }
  }
}

TEST(LineFit, TotalLeastSquares) {
  std::vector<cv::Point2d> pts;
  for (int i = 0; i < 50; ++i) pts.emplace_back(i, 0.5 * i + 3);
  const auto l = fit_line_tls(pts);
  ASSERT_TRUE(l);
  EXPECT_NEAR(std::fabs(l->angle_deg()), std::atan(0.5) * 180 / CV_PI, 1e-9);
  EXPECT_NEAR(l->signed_distance({10, 8}), 0, 1e-9);
  EXPECT_FALSE(fit_line_tls({{1, 1}}));
  EXPECT_FALSE(fit_line_tls({{1, 1}, {1, 1}}));
}

TEST(LineFit, ShrinkingBandLeavesOutliersAndNeedsItsSpan) {
  // 80 points on y = 0.2·x + 10, and 20 far off: the band closes on the line and drops them.
  std::vector<cv::Point2d> pts;
  for (int i = 0; i < 80; ++i) pts.emplace_back(i, 0.2 * i + 10 + (i % 2 ? 0.3 : -0.3));
  for (int i = 0; i < 20; ++i) pts.emplace_back(4 * i, 0.2 * 4 * i + 10 + 40);
  Line line = Line::from_angle_point(0.25, {40, 18});  // a rough start
  std::vector<cv::Point2d> inliers;
  BandFitWorkspace ws;
  ASSERT_TRUE(fit_line_in_shrinking_band(pts, {3, 30.0, 2.0, 8, 0}, ws, line, inliers));
  EXPECT_EQ(inliers.size(), 80u);
  EXPECT_NEAR(line.angle_deg(), std::atan(0.2) * 180 / CV_PI, 0.05);
  EXPECT_NEAR(line.signed_distance({40, 18}), 0, 0.05);
  // Too few points in the band, or points spanning too little: the start line is kept.
  Line start = Line::from_angle_point(0.0, {0, 500});
  Line kept = start;
  inliers.clear();
  EXPECT_FALSE(fit_line_in_shrinking_band(pts, {3, 5.0, 2.0, 8, 0}, ws, kept, inliers));
  EXPECT_TRUE(inliers.empty());
  EXPECT_DOUBLE_EQ(kept.c, start.c);
  kept = line;
  EXPECT_FALSE(fit_line_in_shrinking_band(pts, {3, 30.0, 2.0, 8, 1000.0}, ws, kept, inliers));
}

TEST(LineFit, BoundarySupportIsTheShareWithinTheDistance) {
  const Line l = Line::through({0, 0}, {10, 0});
  const std::vector<cv::Point2d> pts{{0, 0.5}, {1, -1.9}, {2, 2.5}, {3, 10}};
  EXPECT_DOUBLE_EQ(boundary_support(l, pts), 0.5);
  EXPECT_DOUBLE_EQ(boundary_support(l, pts, 3.0), 0.75);
  EXPECT_DOUBLE_EQ(boundary_support(l, {}), 0.0);
}

namespace {
// A true horizon for the floor's tests: through `origin` at `angle_deg`, its sky on the normal's
// side, and a line oriented toward the same sky.
struct TrueHorizon {
  cv::Point2d dir, normal, origin;
  Line line;
  TrueHorizon(double angle_deg, cv::Point2d o)
      : dir(std::cos(angle_deg * CV_PI / 180), std::sin(angle_deg * CV_PI / 180)),
        normal(-dir.y, dir.x),
        origin(o),
        line(Line::from_angle_point(angle_deg * CV_PI / 180, o).oriented_toward(o + 10 * normal)) {}
  Line sky_side_of(const Line& l) const { return l.a * line.a + l.b * line.b >= 0 ? l : l.flipped(); }
};
}  // namespace

// A horizon at 15° with an edge noise of 0.5 px: on its own the floor leaves the line where it
// is; under clutter (three quarters of it hidden by "trees" 4–30 px tall, in runs) the floor
// finds it within a pixel, where the middle of the boundary lies many pixels above it. Leaks
// farther than the band below are ignored.
TEST(LineFit, TheFloorIsTheHorizonUnderClutterAndLeavesACleanEdge) {
  const TrueHorizon h(15, {50, 200});
  const cv::Point2d dir = h.dir, normal = h.normal, origin = h.origin;
  const Line truth = h.line;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> height(4, 30), u(0, 1);
  std::vector<cv::Point2d> clean, cluttered;
  double tree = 0;
  for (int i = 0; i < 600; ++i) {
    const cv::Point2d on = origin + (0.7 * i) * dir;
    clean.push_back(on + noise(rng) * normal);
    if (i % 12 == 0) tree = u(rng) < 0.75 ? height(rng) : 0;  // runs of 12 points
    cluttered.push_back(on + (tree + noise(rng)) * normal);
  }
  for (int i = 0; i < 20; ++i) cluttered.push_back(origin + (21.0 * i) * dir - 40 * normal);  // leaks
  FloorFitWorkspace ws;
  const FloorFit c = fit_line_floor(clean, truth, FloorFitParams{0.1, 20}, ws);
  ASSERT_TRUE(c.valid);
  EXPECT_NEAR(c.noise_px, 0.5, 0.1);
  EXPECT_LE(std::fabs(c.shift_px), 0.3);
  const Line mid = h.sky_side_of(*fit_line_tls(cluttered));
  const double mid_offset = mid.signed_distance(origin + 200 * dir);
  EXPECT_LT(mid_offset, -5);  // the middle of the boundary: the truth lies far on its ground side
  const FloorFit f = fit_line_floor(cluttered, mid, FloorFitParams{0.1, 20}, ws);
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.line.signed_distance(origin + 200 * dir), 0, 1.0);
  EXPECT_DOUBLE_EQ(f.line.angle_deg(), mid.angle_deg());
  EXPECT_FALSE(fit_line_floor(std::vector<cv::Point2d>(3, origin), truth, FloorFitParams{}, ws).valid);
}

// A horizon at 10° seen through a clearing (the first 40 % of the points, edge noise 0.2 px) and
// hidden by trees 6–20 px tall, with steep sides, over the rest: the trees tilt the boundary's
// general direction, and the floor turns onto the clearing's stretch, to its direction and its
// place. A hill's straight flank, which lies under the rest of the boundary too but leaves its
// line gradually (the valley's curve is tangent to it), is terrain: the floor keeps the general
// direction. The smaller of the two noise estimates is the floor's σ.
TEST(LineFit, TheFloorTurnsOntoAClearingNotOntoAHillsFlank) {
  const TrueHorizon h(10, {40, 150});
  const cv::Point2d dir = h.dir, normal = h.normal, origin = h.origin;
  const Line truth = h.line;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::uniform_real_distribution<double> height(6, 20);
  std::vector<cv::Point2d> trees, hill;
  double crown = 0;
  for (int i = 0; i < 160; ++i) {
    const double t = 3.0 * i;
    if (i % 4 == 0) crown = height(rng);
    const double dome = crown * (1 - 0.5 * std::pow((i % 4 - 1.5) / 1.5, 2));  // rounded, steep-sided
    const double u = t - 192;  // the stretch ends at t = 192 (64 points)
    trees.push_back(origin + t * dir + ((u < 0 ? 0 : dome) + noise(rng)) * normal);
    // A hill's flank down to a valley 3 px above the hidden horizon, and the valley's far side,
    // whose curve leaves the flank's line tangentially.
    hill.push_back(origin + t * dir + (3 - 0.07 * u + (u < 0 ? 0 : 0.0005 * u * u) + noise(rng)) * normal);
  }
  auto general = [&](const std::vector<cv::Point2d>& pts) { return h.sky_side_of(*fit_line_tls(pts)); };
  FloorFitParams p{0.1, 20, 0.2};
  FloorFitWorkspace ws;
  const Line band = general(trees);
  EXPECT_GT(std::fabs(band.angle_deg() - truth.angle_deg()), 1.0);  // the trees tilt it
  const FloorFit parallel = fit_line_floor(trees, band, p, ws);
  ASSERT_TRUE(parallel.valid);
  EXPECT_EQ(parallel.tilt_rad, 0.0);
  EXPECT_LE(parallel.noise_px, 0.2);  // the crowns make the neighbour differences large
  p.max_tilt = 0.1;
  const FloorFit turned = fit_line_floor(trees, band, p, ws);
  ASSERT_TRUE(turned.valid);
  EXPECT_NEAR(turned.line.angle_deg(), truth.angle_deg(), 0.2);
  EXPECT_NEAR(turned.line.signed_distance(origin + 100 * dir), 0, 0.3);
  EXPECT_NEAR(turned.line.signed_distance(origin + 400 * dir), 0, 1.0);  // under the trees too
  EXPECT_GT(turned.support, 0.35);
  const FloorFit flank = fit_line_floor(hill, general(hill), p, ws);
  ASSERT_TRUE(flank.valid);
  EXPECT_EQ(flank.tilt_rad, 0.0);
}

// Points along a 400 px line at 20° with noise: independent, then in runs of 10 points that
// share one offset (a ragged skyline). The jackknife's σ must match the spread of the fitted
// angle and offset over many draws, in both cases.
TEST(LineFit, JackknifeSigmaMatchesTheSpreadOfTheFit) {
  const double angle = 20 * CV_PI / 180;
  const cv::Point2d dir(std::cos(angle), std::sin(angle)), normal(-dir.y, dir.x), origin(100, 80);
  for (const int run : {1, 10}) {
    std::mt19937_64 rng(uint64_t(7 + run));
    std::normal_distribution<double> noise(0.0, 0.5);
    double sum_angle = 0, sum_angle2 = 0, sum_offset2 = 0, sum_sigma_angle2 = 0, sum_sigma_offset2 = 0;
    const int draws = 300;
    for (int k = 0; k < draws; ++k) {
      std::vector<cv::Point2d> pts;
      double shared = 0;
      for (int i = 0; i < 400; ++i) {
        if (i % run == 0) shared = noise(rng);
        pts.push_back(origin + double(i) * dir + (shared + (run == 1 ? 0.0 : 0.2 * noise(rng))) * normal);
      }
      const auto fit = fit_line_tls(pts);
      ASSERT_TRUE(fit);
      const LineFitSigma s = line_fit_sigma(pts, *fit);
      ASSERT_TRUE(s.valid);
      const double a = fit->angle_deg() * CV_PI / 180 - angle;
      sum_angle += a;
      sum_angle2 += a * a;
      const double offset = (s.centre_px - origin).dot(normal);  // the true line passes through origin
      sum_offset2 += offset * offset;
      sum_sigma_angle2 += s.angle_rad * s.angle_rad;
      sum_sigma_offset2 += s.offset_px * s.offset_px;
    }
    const double var_angle = sum_angle2 / draws - (sum_angle / draws) * (sum_angle / draws);
    EXPECT_NEAR(sum_sigma_angle2 / draws / var_angle, 1.0, 0.3) << "runs of " << run;
    EXPECT_NEAR(sum_sigma_offset2 / sum_offset2, 1.0, 0.3) << "runs of " << run;
  }
}

TEST(LineFit, JackknifeSigmaIgnoresTheBendAndNeedsPoints) {
  // A noiseless arc (3 px sagitta over 400 px, a horizon's curvature): no spread of the fit.
  std::vector<cv::Point2d> arc;
  for (int i = -200; i <= 200; ++i) arc.emplace_back(i + 240, 150 + 3.0 * (1 - (i / 200.0) * (i / 200.0)));
  const auto fit = fit_line_tls(arc);
  ASSERT_TRUE(fit);
  const LineFitSigma s = line_fit_sigma(arc, *fit);
  ASSERT_TRUE(s.valid);
  EXPECT_LT(s.angle_rad, 1e-6);
  EXPECT_LT(s.offset_px, 1e-3);
  // Fewer than two points per block, or all of them at one place: no σ.
  EXPECT_FALSE(line_fit_sigma(std::vector<cv::Point2d>(arc.begin(), arc.begin() + 20), *fit).valid);
  EXPECT_FALSE(line_fit_sigma(std::vector<cv::Point2d>(50, cv::Point2d(3, 4)), *fit).valid);
}

// The horizon's plane from the rays of its boundary on a fisheye's raw frame: exact from an arc at
// the rim, past the ±60° a pinhole view keeps and nearly to 90°; its sign from the line's sky
// side; nothing from too few rays.
TEST(HorizonPlane, TheUpOfABoundaryAtAFisheyesRimIsThatOfItsRays) {
  const CameraModel cam = CameraModel::fisheye_from_hfov({480, 300}, 160);
  for (const Attitude att : {Attitude{20, -62}, Attitude{-35, -55}, Attitude{150, 58}, Attitude{5, -3}}) {
    const cv::Vec3d up = up_in_camera(att, cam);
    std::vector<cv::Point2d> curve;
    const std::optional<Line> chord = horizon_curve_px(up, 0.0, cam, 720, curve);
    ASSERT_TRUE(chord) << att.roll_deg << " " << att.pitch_deg;
    // The quarter of the curve at one end: a short arc near the frame's border.
    const std::vector<cv::Point2d> arc(curve.begin(), curve.begin() + std::max<size_t>(curve.size() / 4, 8));
    double max_off_axis_deg = 0;
    for (const cv::Point2d& p : arc) {
      const cv::Point2d q = cam.undistort_points({p})[0];
      max_off_axis_deg = std::max(max_off_axis_deg,
                                  std::atan(std::hypot((q.x - cam.cx) / cam.fx, (q.y - cam.cy) / cam.fy)) * kDegPerRad);
    }
    if (att.pitch_deg < -50) { EXPECT_GT(max_off_axis_deg, 70.0) << "the arc lies at the rim"; }
    const std::optional<cv::Vec3d> found = horizon_up_from_boundary(arc, *chord, cam);
    ASSERT_TRUE(found) << att.roll_deg << " " << att.pitch_deg;
    EXPECT_GT(found->dot(up), std::cos(0.01 * kRadPerDeg)) << att.roll_deg << " " << att.pitch_deg;
    const std::optional<cv::Vec3d> flipped = horizon_up_from_boundary(arc, chord->flipped(), cam);
    ASSERT_TRUE(flipped);
    EXPECT_LT(flipped->dot(up), -std::cos(0.01 * kRadPerDeg)) << "the sky side follows the line's";
  }
  const std::vector<cv::Point2d> few{{10, 10}, {20, 12}, {30, 15}};
  EXPECT_FALSE(horizon_up_from_boundary(few, Line{0, -1, 12}, cam));
  const std::vector<cv::Point2d> one_ray(20, cv::Point2d(100, 80));
  EXPECT_FALSE(horizon_up_from_boundary(one_ray, Line{0, -1, 80}, cam)) << "rays along one direction span no plane";
}
