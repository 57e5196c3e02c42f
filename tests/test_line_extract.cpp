// GHLD stage 3 (III-D, Algorithm 1) and the refinements beyond it, on rendered horizons.
#include "horizon/ghld.hpp"
#include "ghld/line_extract.hpp"
#include "geometry/line_fit.hpp"
#include "horizon/attitude.hpp"
#include "horizon/eval.hpp"
#include "test_util.hpp"

#include <opencv2/imgproc.hpp>

using namespace horizon;

namespace {
cv::Mat half_plane_mask(cv::Size s, const Line& l) {
  cv::Mat m(s, CV_8U);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) m.at<uint8_t>(y, x) = l.signed_distance({double(x), double(y)}) > 0 ? 255 : 0;
  return m;
}
}  // namespace

TEST(LineExtract, PaperAlgorithmRecoversAStraightMaskBoundary) {
  const cv::Size s(240, 150);
  for (double angle : {-40.0, -12.5, 0.0, 7.0, 33.0}) {
    const Line truth = Line::from_angle_point(angle * CV_PI / 180, {120.3, 70.6}).oriented_toward({120, -1000});
    ghld::LineWorkspace ws;
    const auto r = ghld::extract_horizon_line(half_plane_mask(s, truth), ghld::LineParams{}, ws);
    ASSERT_TRUE(r.found) << r.reason;
    const auto e = line_errors(r.line, truth, s);
    EXPECT_LT(e.angle_deg, 0.3) << "angle " << angle;
    EXPECT_LT(e.rho_px, 1.0) << "angle " << angle;
    EXPECT_GT(r.line.signed_distance({120, -1000}), 0) << "sky side must be positive";
    EXPECT_FALSE(r.cluster.empty());
  }
}

TEST(LineExtract, AngleClusteringIgnoresASecondDirection) {
  // A boundary with a long straight part and a short spike of another direction (a tower): the
  // cluster of step 5 is the long part's, RANSAC and the weighted mean keep its angle.
  const cv::Size s(240, 150);
  const Line truth = Line::from_angle_point(5 * CV_PI / 180, {120, 80}).oriented_toward({120, 0});
  cv::Mat m = half_plane_mask(s, truth);
  cv::rectangle(m, cv::Rect(150, 30, 8, 60), cv::Scalar(0), cv::FILLED);  // a dark tower into the sky
  ghld::LineWorkspace ws;
  const auto r = ghld::extract_horizon_line(m, ghld::LineParams{}, ws);
  ASSERT_TRUE(r.found);
  EXPECT_LT(line_errors(r.line, truth, s).angle_deg, 0.5);
}

TEST(LineExtract, CleanRenderedHorizonWithinATenthOfADegree) {
  const CameraModel cam = test::test_camera();
  ghld::GhldDetector det(ghld::GhldParams::tuned());
  for (double roll : {-35.0, -10.0, 0.0, 4.0, 25.0, 50.0}) {
    const Attitude att{roll, 3.0};
    const RenderedFrame fr = render_forward(cam, att, 30.0, {0, 0}, test::clean_scene());
    const Detection d = det.detect(fr.bgr);
    ASSERT_TRUE(d.has_horizon) << d.reason;
    const auto e = line_errors(d.line, fr.horizon, cam.size);
    EXPECT_LT(e.angle_deg, 0.1) << "roll " << roll;
    EXPECT_LT(e.rho_px, 1.0) << "roll " << roll;
  }
}

TEST(LineExtract, OuterContourMatchesFindContours) {
  // Random blobs with holes, islands and diagonal pinches: the filled outer contour and its
  // points off the image border must be exactly OpenCV's (RETR_EXTERNAL, CHAIN_APPROX_NONE).
  cv::RNG rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const cv::Size s(60 + trial, 40 + trial / 2);
    cv::Mat noise(s, CV_32F), mask;
    rng.fill(noise, cv::RNG::UNIFORM, 0, 1);
    if (trial % 2) cv::GaussianBlur(noise, noise, {0, 0}, 1.0 + trial % 5);
    cv::Scalar mean = cv::mean(noise);
    cv::compare(noise, mean[0], mask, cv::CMP_GT);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::Mat filled_cv = cv::Mat::zeros(s, CV_8U), boundary_cv = cv::Mat::zeros(s, CV_8U);
    cv::drawContours(filled_cv, contours, -1, cv::Scalar(255), cv::FILLED);
    for (auto& c : contours)
      for (auto& q : c)
        if (q.x > 0 && q.y > 0 && q.x < s.width - 1 && q.y < s.height - 1) boundary_cv.at<uint8_t>(q) = 255;
    cv::Mat filled, boundary;
    std::vector<int> stack;
    ghld::outer_contour(mask, filled, boundary, stack);
    EXPECT_EQ(cv::countNonZero(filled != filled_cv), 0) << "trial " << trial;
    EXPECT_EQ(cv::countNonZero(boundary != boundary_cv), 0) << "trial " << trial;
  }
}

TEST(LineExtract, DetectIntoReusesBuffersAndAgreesWithDetect) {
  // detect_into keeps the caller's buffers across frames; each frame's answer must be the one a
  // fresh detect() gives (nothing left over from the previous frame, including a failed one).
  const CameraModel cam = test::test_camera();
  ghld::GhldDetector reused(ghld::GhldParams::tuned()), fresh(ghld::GhldParams::tuned());
  Detection out;
  const uint8_t* mask_buffer = nullptr;
  for (double roll : {-20.0, 5.0, 0.0, 30.0}) {
    const RenderedFrame fr = render_forward(cam, {roll, 2.0}, 30.0, {0, 0}, test::clean_scene());
    if (roll == 0.0) {
      // A frame with no horizon in between (a uniform grey sky): no line, a reason, no mask.
      const cv::Mat blank(cam.size, CV_8UC3, cv::Scalar(128, 128, 128));
      reused.detect_into(blank, nullptr, out);
      EXPECT_FALSE(out.has_horizon);
      EXPECT_FALSE(out.reason.empty());
      EXPECT_TRUE(out.sky_mask.empty());
      mask_buffer = nullptr;
    }
    reused.detect_into(fr.bgr, nullptr, out);
    const Detection ref = fresh.detect(fr.bgr);
    ASSERT_TRUE(out.has_horizon) << out.reason;
    EXPECT_DOUBLE_EQ(out.line.a, ref.line.a);
    EXPECT_DOUBLE_EQ(out.line.c, ref.line.c);
    EXPECT_DOUBLE_EQ(out.confidence, ref.confidence);
    EXPECT_EQ(out.boundary_px.size(), ref.boundary_px.size());
    EXPECT_EQ(out.segments_px.size(), ref.segments_px.size());
    EXPECT_EQ(cv::countNonZero(out.sky_mask != ref.sky_mask), 0);
    EXPECT_TRUE(out.reason.empty());
    if (mask_buffer) {
      EXPECT_EQ(out.sky_mask.data, mask_buffer) << "the mask buffer should be reused";
    }
    mask_buffer = out.sky_mask.data;
  }
}

namespace {
// Fraction of the length of segments `a` that lies within about a pixel of segments `b`.
double coverage(const std::vector<cv::Vec4f>& a, const std::vector<cv::Vec4f>& b, cv::Size size) {
  cv::Mat near_b = cv::Mat::zeros(size, CV_8U);
  for (auto& t : b)
    cv::line(near_b, {int(std::lround(t[0])), int(std::lround(t[1]))}, {int(std::lround(t[2])), int(std::lround(t[3]))},
             255, 3);
  double total = 0, in = 0;
  for (auto& s : a) {
    const int n = int(std::hypot(s[2] - s[0], s[3] - s[1])) + 1;
    for (int i = 0; i <= n; ++i) {
      const int x = std::clamp(int(std::lround(s[0] + (s[2] - s[0]) * i / n)), 0, size.width - 1);
      const int y = std::clamp(int(std::lround(s[1] + (s[3] - s[1]) * i / n)), 0, size.height - 1);
      total += 1;
      in += near_b.at<uint8_t>(y, x) > 0;
    }
  }
  return total > 0 ? in / total : 1.0;
}
}  // namespace

TEST(Lsd, StraightStepGivesOneSegmentOnTheLine) {
  const cv::Size s(240, 150);
  ghld::LsdWorkspace ws;
  std::vector<cv::Vec4f> segs;
  for (double angle : {-60.0, -33.0, -12.5, 0.0, 7.0, 33.0, 89.0}) {
    const Line truth = Line::from_angle_point(angle * CV_PI / 180, {120.3, 70.6});
    ghld::lsd_detect(half_plane_mask(s, truth), ghld::LsdParams{}, ws, segs);
    ASSERT_FALSE(segs.empty()) << "angle " << angle;
    ASSERT_LE(segs.size(), 2u) << "angle " << angle;  // a near-axis staircase may split once
    double total = 0;
    for (const auto& g : segs) {
      // Both ends on the step: the mask's edge lies half a pixel off the sampled line at most.
      EXPECT_LT(std::fabs(truth.signed_distance({g[0], g[1]})), 0.8) << "angle " << angle;
      EXPECT_LT(std::fabs(truth.signed_distance({g[2], g[3]})), 0.8) << "angle " << angle;
      const double len = std::hypot(g[2] - g[0], g[3] - g[1]);
      // The pixel grid allows a piece to tilt by one pixel over its length (a staircase's run).
      const double tol_deg = std::max(0.3, std::atan(1.0 / len) * 180 / CV_PI);
      EXPECT_LT(angle_diff_deg(std::atan2(g[3] - g[1], g[2] - g[0]) * 180 / CV_PI, angle), tol_deg) << angle;
      total += len;
    }
    cv::Point2d p1, p2;
    ASSERT_TRUE(clip_to_image(truth, s, p1, p2));
    EXPECT_GT(total, 0.95 * cv::norm(p2 - p1)) << "angle " << angle;  // the whole step is found
  }
  // A flat image has no gradient at all: no segment.
  ghld::lsd_detect(cv::Mat(s, CV_8U, cv::Scalar(90)), ghld::LsdParams{}, ws, segs);
  EXPECT_TRUE(segs.empty());
  EXPECT_THROW(ghld::lsd_detect(cv::Mat(s, CV_8UC3), ghld::LsdParams{}, ws, segs), Error);
  // Parameters are validated once, where a detector is built, not on every call.
  ghld::GhldParams bad = ghld::GhldParams::tuned();
  bad.line.lsd.scale = 0;
  EXPECT_THROW(bad.line.lsd.validate(), Error);
  EXPECT_THROW(ghld::GhldDetector{bad}, Error);
}

TEST(Lsd, FindsWhatOpenCvsLsdFindsOnARenderedFrame) {
  // Same algorithm, parameters and resampling as cv::createLineSegmentDetector(LSD_REFINE_STD);
  // only the order of equal-norm seeds differs, so a few segments may split at other places:
  // compare coverage both ways, and how many of OpenCV's longer segments we find end to end.
  const CameraModel cam = test::test_camera();
  SceneParams sc;
  cv::Mat gray;
  cv::cvtColor(render_forward(cam, {12, 3}, 40, {0, 0}, sc).bgr, gray, cv::COLOR_BGR2GRAY);
  ghld::LsdWorkspace ws;
  std::vector<cv::Vec4f> ours, theirs;
  ghld::lsd_detect(gray, ghld::LsdParams{}, ws, ours);
  cv::createLineSegmentDetector(cv::LSD_REFINE_STD)->detect(gray, theirs);
  ASSERT_GT(theirs.size(), 20u);
  EXPECT_GT(coverage(theirs, ours, gray.size()), 0.97);
  EXPECT_GT(coverage(ours, theirs, gray.size()), 0.97);
  EXPECT_NEAR(double(ours.size()), double(theirs.size()), 0.1 * double(theirs.size()));
  int longer = 0, matched = 0;
  for (auto& t : theirs) {
    if (std::hypot(t[2] - t[0], t[3] - t[1]) < 10) continue;
    ++longer;
    for (auto& o : ours) {
      const double same = std::max(std::hypot(o[0] - t[0], o[1] - t[1]), std::hypot(o[2] - t[2], o[3] - t[3]));
      const double flipped = std::max(std::hypot(o[0] - t[2], o[1] - t[3]), std::hypot(o[2] - t[0], o[3] - t[1]));
      if (std::min(same, flipped) < 1.5) { ++matched; break; }
    }
  }
  EXPECT_GT(double(matched), 0.85 * longer) << matched << " of " << longer;
}

TEST(LineExtract, FitLineTls) {
  std::vector<cv::Point2d> pts;
  for (int i = 0; i < 50; ++i) pts.emplace_back(i, 0.5 * i + 3);
  const auto l = fit_line_tls(pts);
  ASSERT_TRUE(l);
  EXPECT_NEAR(std::fabs(l->angle_deg()), std::atan(0.5) * 180 / CV_PI, 1e-9);
  EXPECT_NEAR(l->signed_distance({10, 8}), 0, 1e-9);
  EXPECT_FALSE(fit_line_tls({{1, 1}}));
  EXPECT_FALSE(fit_line_tls({{1, 1}, {1, 1}}));
}
