// GHLD stage 3 (III-D, Algorithm 1) and the refinements beyond it, on rendered horizons.
#include "ghld/detector.hpp"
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
