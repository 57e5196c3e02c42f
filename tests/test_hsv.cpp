// The second paper's detector (seed 001, 2.2–2.4) on rendered scenes.
#include "geometry/line_fit.hpp"
#include "horizon/attitude.hpp"
#include "horizon/eval.hpp"
#include "horizon/hsv.hpp"
#include "hsv/edges.hpp"
#include "hsv/segment.hpp"
#include "test_util.hpp"

#include <opencv2/imgproc.hpp>

using namespace horizon;

namespace {
RenderedFrame blue_scene(double roll, double pitch, uint64_t seed = 2) {
  return render_forward(test::test_camera(), {roll, pitch}, 10, {0, 0}, test::clean_scene(seed));
}
double precision(const cv::Mat& pred, const cv::Mat& truth) {
  const double tp = cv::countNonZero(pred & truth), p = cv::countNonZero(pred);
  return p > 0 ? tp / p : 0;
}
}  // namespace

TEST(HsvSegment, MaskMatchesARenderedBlueSky) {
  const RenderedFrame fr = blue_scene(12, 6);
  // The paper's rule: only the saturated blue, never the ground.
  const cv::Mat paper = hsv::segment_hsv(fr.bgr);
  EXPECT_GT(precision(paper, fr.sky_mask), 0.99);
  EXPECT_GT(cv::countNonZero(paper), 0.1 * fr.bgr.total());
  // With the pale sky near the horizon grown in (tuned), the whole sky.
  hsv::HsvSegmentParams p;
  p.grow_pale = true;
  const cv::Mat grown = hsv::segment_hsv(fr.bgr, p);
  EXPECT_GT(mask_iou(grown, fr.sky_mask), 0.95);
  EXPECT_GT(mask_iou(grown, fr.sky_mask), mask_iou(paper, fr.sky_mask));
}

TEST(HsvEdges, CannyAndPphtRecoverARenderedHorizon) {
  for (double roll : {-25.0, 0.0, 14.0}) {
    const RenderedFrame fr = blue_scene(roll, 2);
    const auto canny = hsv::adaptive_bilateral_canny(fr.sky_mask, hsv::CannyParams{});
    EXPECT_GT(canny.high, canny.low);
    const auto pick = hsv::pick_horizon_segments(canny.edges, fr.sky_mask, hsv::HoughParams{});
    ASSERT_TRUE(pick.found) << "roll " << roll;
    EXPECT_LT(angle_diff_deg(pick.line.angle_deg(), fr.horizon.angle_deg()), 0.2) << "roll " << roll;
    EXPECT_GT(pick.agreement, 0.9);
  }
}

TEST(HsvEdges, BandBilateralIsOpenCvs) {
  // The bilateral filter of the Canny stage runs only on the rows whose windows vary; the output
  // must be cv::bilateralFilter's, pixel for pixel: on the sky masks of rendered scenes (level,
  // tilted, the boundary near the top and the bottom edge), a mask with a cloud hole far from the
  // horizon (two bands of varying rows), a constant image, noise and a tiny image.
  std::vector<cv::Mat> images;
  hsv::HsvSegmentParams tuned;
  tuned.grow_pale = true;
  for (const auto& att : {std::pair{0.0, 0.0}, std::pair{25.0, 8.0}, std::pair{-10.0, -20.0}, std::pair{5.0, 24.0}})
    images.push_back(hsv::segment_hsv(blue_scene(att.first, att.second).bgr, tuned));
  cv::Mat holed = images[0].clone();
  cv::circle(holed, {holed.cols / 3, 6}, 4, cv::Scalar(0), cv::FILLED);
  images.push_back(holed);
  images.push_back(cv::Mat(40, 60, CV_8U, cv::Scalar(255)));
  cv::Mat noise(50, 70, CV_8U);
  cv::RNG(3).fill(noise, cv::RNG::UNIFORM, 0, 256);
  images.push_back(noise);
  images.push_back(cv::Mat(cv::Mat_<uint8_t>({2, 3}, {0, 255, 0, 255, 255, 0})));
  // σ_color = 40 is what the adaptive rule gives a binary mask; at 400 a pixel across the
  // boundary still weighs (exp(−255²/(2·400²)) = 0.82), so a row that reaches a varying row only
  // at the window's edge must be filtered too.
  for (const cv::Mat& im : images)
    for (const int d : {1, 3, 9, 15})
      for (const double sigma_color : {40.0, 400.0}) {
        cv::Mat ours, theirs;
        hsv::bilateral_filter_rows_u8(im, d, sigma_color, 8.0, ours);
        cv::bilateralFilter(im, theirs, d, sigma_color, 8.0);
        EXPECT_EQ(cv::countNonZero(ours != theirs), 0) << im.size() << " d = " << d << " σ_color = " << sigma_color;
      }
}

TEST(HsvEdges, NoiseEstimate) {
  cv::Mat g(200, 200, CV_8U, cv::Scalar(128));
  EXPECT_NEAR(hsv::noise_sigma_immerkaer(g), 0.0, 1e-9);
  cv::Mat n(200, 200, CV_32F);
  cv::RNG(3).fill(n, cv::RNG::NORMAL, 128, 5);
  n.convertTo(g, CV_8U);
  EXPECT_NEAR(hsv::noise_sigma_immerkaer(g), 5.0, 0.6);
}

TEST(HsvDetector, FindsTheHorizonUnderABlueSky) {
  hsv::HsvDetector det(hsv::HsvParams::tuned());
  for (double roll : {-30.0, 5.0, 40.0}) {
    const RenderedFrame fr = blue_scene(roll, 5, 7);
    const Detection d = det.detect(fr.bgr);
    ASSERT_TRUE(d.has_horizon) << d.reason;
    const auto e = line_errors(d.line, fr.horizon, fr.bgr.size());
    EXPECT_LT(e.angle_deg, 0.2) << "roll " << roll;
    EXPECT_LT(e.rho_px, 2.0) << "roll " << roll;
    EXPECT_GT(d.line.signed_distance({fr.bgr.cols / 2.0, -1000.0}) * (std::fabs(roll) < 90 ? 1 : -1), 0);
  }
}

TEST(HsvDetector, AbstainsOnAGreySkyWithoutBlue) {
  SceneParams s = test::clean_scene(3);
  s.overcast = true;
  const RenderedFrame fr = render_forward(test::test_camera(), {10, 2}, 0, {0, 0}, s);
  for (auto params : {hsv::HsvParams::paper(), hsv::HsvParams::tuned()}) {
    hsv::HsvDetector det(params);
    const Detection d = det.detect(fr.bgr);
    EXPECT_FALSE(d.has_horizon);
    EXPECT_NE(d.reason.find("no blue sky"), std::string::npos) << d.reason;
  }
}

TEST(HsvAttitude, ThePapersCalibrationAndClosedForm) {
  // Section 2.4's camera: fx = 417.4831, fy = 417.5472, u0 = 327.8796, v0 = 214.3221. For the
  // horizon v = k·u + b the paper's model gives roll = atan(−k·fx/fy) and
  // pitch = atan((k·u0 + b − v0)·cos(roll)/fy); the shared pinhole implementation must agree.
  CameraModel cam;
  cam.size = {656, 429};
  cam.fx = 417.4831;
  cam.fy = 417.5472;
  cam.cx = 327.8796;
  cam.cy = 214.3221;
  cam.validate();
  for (double roll : {-30.0, -7.5, 0.0, 12.0, 28.0})
    for (double pitch : {-15.0, -2.0, 0.0, 6.0, 18.0}) {
      const Line l = line_from_attitude({roll, pitch}, cam);
      const double k = -l.a / l.b, b = -l.c / l.b;
      const double roll_cf = std::atan(-k * cam.fx / cam.fy);
      const double pitch_cf = std::atan((k * cam.cx + b - cam.cy) * std::cos(roll_cf) / cam.fy);
      const Attitude a = attitude_from_line(l, cam);
      EXPECT_NEAR(a.roll_deg, roll_cf * 180 / CV_PI, 1e-9);
      EXPECT_NEAR(a.pitch_deg, pitch_cf * 180 / CV_PI, 1e-9);
      EXPECT_NEAR(a.roll_deg, roll, 1e-9);
      EXPECT_NEAR(a.pitch_deg, pitch, 1e-9);
    }
}

TEST(HsvDetector, DehazeFrontEndServesAnyMethod) {
  SceneParams s = test::clean_scene(5);
  s.visibility_m = 1000;
  const RenderedFrame fr = render_forward(test::test_camera(), {6, 0}, 0, {0, 0}, s);
  for (const Method m : {Method::kGhld, Method::kHsv}) {
    DetectorOptions o;
    o.method = m;
    o.dehaze = true;
    auto d = make_detector(o);
    EXPECT_EQ(d->name(), std::string(method_name(m)) + "+dehaze");
    EXPECT_NO_THROW(d->detect(fr.bgr));
  }
}
