// GHLD stage 3 (III-D, Algorithm 1) and the refinements beyond it, on rendered horizons.
#include "geometry/line_fit.hpp"
#include "ghld/line_extract.hpp"
#include "horizon/attitude.hpp"
#include "horizon/eval.hpp"
#include "horizon/ghld.hpp"
#include "test_util.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

using namespace horizon;

TEST(LineExtract, PaperAlgorithmRecoversAStraightMaskBoundary) {
  const cv::Size s(240, 150);
  for (double angle : {-40.0, -12.5, 0.0, 7.0, 33.0}) {
    const Line truth = Line::from_angle_point(angle * CV_PI / 180, {120.3, 70.6}).oriented_toward({120, -1000});
    ghld::LineWorkspace ws;
    const auto r = ghld::extract_horizon_line(test::half_plane_mask(s, truth), ghld::LineParams{}, ws);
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
  cv::Mat m = test::half_plane_mask(s, truth);
  cv::rectangle(m, cv::Rect(150, 30, 8, 60), cv::Scalar(0), cv::FILLED);  // a dark tower into the sky
  ghld::LineWorkspace ws;
  const auto r = ghld::extract_horizon_line(m, ghld::LineParams{}, ws);
  ASSERT_TRUE(r.found);
  EXPECT_LT(line_errors(r.line, truth, s).angle_deg, 0.5);
}

TEST(LineExtract, ASkyBandHasTwoPartsAndTheSecondIsItsOtherSide) {
  // A band of sky across the frame (a glow between the ground and a darker upper sky): its
  // boundary has two parts, one on each side. Step 2 keeps the larger; kSecond keeps the other.
  const cv::Size s(160, 100);
  cv::Mat m = cv::Mat::zeros(s, CV_8U);
  cv::rectangle(m, cv::Rect(0, 40, 160, 30), cv::Scalar(255), cv::FILLED);
  cv::rectangle(m, cv::Rect(30, 36, 20, 4), cv::Scalar(255), cv::FILLED);  // the upper part is longer
  ghld::LineWorkspace ws;
  const auto top = ghld::extract_horizon_line(m, ghld::LineParams{}, ws);
  ASSERT_TRUE(top.found) << top.reason;
  const auto bottom = ghld::extract_horizon_line(m, ghld::LineParams{}, ws, nullptr, ghld::BoundaryPart::kSecond);
  ASSERT_TRUE(bottom.found) << bottom.reason;
  EXPECT_GE(top.boundary.size(), bottom.boundary.size());
  EXPECT_EQ(size_t(top.second_part_points), bottom.boundary.size());
  const Line upper = Line::from_angle_point(0, {80, 39.5}).oriented_toward({80, 100});
  const Line lower = Line::from_angle_point(0, {80, 69.5}).oriented_toward({80, 0});
  EXPECT_LT(line_errors(top.line, upper, s).rho_px, 1.5);
  EXPECT_LT(line_errors(bottom.line, lower, s).rho_px, 1.5);
  // Each line has the band on its sky side: the mask alone cannot tell which side is the sky.
  EXPECT_GT(top.line.signed_distance({80, 55}), 0);
  EXPECT_GT(bottom.line.signed_distance({80, 55}), 0);
  // A half-plane sky has one part only.
  const auto one = ghld::extract_horizon_line(test::half_plane_mask(s, lower), ghld::LineParams{}, ws);
  ASSERT_TRUE(one.found);
  EXPECT_EQ(one.second_part_points, 0);
  ghld::GhldParams bad = ghld::GhldParams::tuned();
  for (double f : {-0.1, 1.5, std::nan("")}) {
    bad.line.second_part_fraction = f;
    EXPECT_THROW(ghld::GhldDetector{bad}, Error) << f;
  }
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
    if (mask_buffer) { EXPECT_EQ(out.sky_mask.data, mask_buffer) << "the mask buffer should be reused"; }
    mask_buffer = out.sky_mask.data;
  }
}
