// Retinex + dark-channel dehazing (seed 001, 2.1) on rendered scenes.
#include "image/dehaze.hpp"
#include "test_util.hpp"

#include <opencv2/imgproc.hpp>

using namespace horizon;

namespace {
cv::Mat scene(double visibility_m, double brightness = 1.0) {
  SceneParams s = test::clean_scene(4);
  s.visibility_m = visibility_m;
  s.brightness = brightness;
  s.noise_sigma = 1.0;
  return render_forward(test::test_camera(), {8, -6}, 20, {0, 0}, s).bgr;
}
}  // namespace

TEST(Dehaze, RaisesContrastAndEntropyOnAHazyScene) {
  const cv::Mat hazy = scene(900);
  hsv::DehazeDiagnostics d;
  hsv::DehazeWorkspace ws;
  const cv::Mat out = hsv::dehaze(hazy, hsv::DehazeParams{}, ws, &d);
  const auto q0 = hsv::image_quality(hazy), q1 = hsv::image_quality(out);
  EXPECT_GT(q1.rms_contrast, 1.2 * q0.rms_contrast);
  EXPECT_GT(q1.entropy_bits, q0.entropy_bits + 0.2);
  EXPECT_GT(q1.average_gradient, 1.5 * q0.average_gradient);
  // The atmospheric light is the pale horizon colour (BGR ≈ 0.97, 0.91, 0.86).
  EXPECT_GT(d.atmospheric_light[0], 0.85);
  EXPECT_LT(d.mean_transmission, 0.9);
}

TEST(Dehaze, LeavesAClearSceneNearlyUnchanged) {
  // "Nearly unchanged" = the same structure (grey images correlate ≥ 0.95), about the same detail
  // (entropy within 10 %) and contrast within 25 %. Colours of the deep blue sky do deepen: the
  // dark channel of a blue sky is not 0 (He et al.'s known sky limitation).
  const cv::Mat clear = scene(0);
  hsv::DehazeDiagnostics d;
  hsv::DehazeWorkspace ws;
  const cv::Mat out = hsv::dehaze(clear, hsv::DehazeParams{}, ws, &d);
  cv::Mat g0, g1, f0, f1;
  cv::cvtColor(clear, g0, cv::COLOR_BGR2GRAY);
  cv::cvtColor(out, g1, cv::COLOR_BGR2GRAY);
  g0.convertTo(f0, CV_64F);
  g1.convertTo(f1, CV_64F);
  cv::Scalar m0, s0, m1, s1;
  cv::meanStdDev(f0, m0, s0);
  cv::meanStdDev(f1, m1, s1);
  const double corr = cv::mean((f0 - m0[0]).mul(f1 - m1[0]))[0] / (s0[0] * s1[0]);
  EXPECT_GT(corr, 0.95);
  const auto q0 = hsv::image_quality(clear), q1 = hsv::image_quality(out);
  EXPECT_NEAR(q1.entropy_bits, q0.entropy_bits, 0.10 * q0.entropy_bits);
  EXPECT_NEAR(q1.rms_contrast, q0.rms_contrast, 0.25 * q0.rms_contrast);
  EXPECT_LT(d.reflectance_weight, 0.3);
}

TEST(Dehaze, EnhancesALowLightScene) {
  const cv::Mat dark = scene(0, 0.25);
  hsv::DehazeDiagnostics d;
  hsv::DehazeWorkspace ws;
  const cv::Mat out = hsv::dehaze(dark, hsv::DehazeParams{}, ws, &d);
  EXPECT_NEAR(d.reflectance_weight, 1.0, 1e-9);  // a dark frame gets the full equalisation
  EXPECT_GT(hsv::image_quality(out).entropy_bits, hsv::image_quality(dark).entropy_bits + 0.5);
  EXPECT_GT(hsv::image_quality(out).average_gradient, 1.5 * hsv::image_quality(dark).average_gradient);
}

TEST(Dehaze, QualityFigures) {
  cv::Mat flat(40, 40, CV_8UC3, cv::Scalar(90, 90, 90));
  EXPECT_NEAR(hsv::image_quality(flat).entropy_bits, 0.0, 1e-12);
  EXPECT_NEAR(hsv::image_quality(flat).rms_contrast, 0.0, 1e-12);
  flat(cv::Rect(0, 0, 40, 20)).setTo(cv::Scalar(200, 200, 200));
  EXPECT_NEAR(hsv::image_quality(flat).entropy_bits, 1.0, 1e-12);
  hsv::DehazeParams p;
  p.omega = 1.5;
  EXPECT_THROW(hsv::dehaze(flat, p), Error);
  EXPECT_THROW(hsv::dehaze(cv::Mat(10, 10, CV_8UC1)), Error);
}

TEST(Dehaze, AReusedWorkspaceGivesWhatAFreshOneGives) {
  // The workspace's buffers follow the frame: frames of two sizes in turn, through one workspace,
  // give the images a fresh workspace gives, and the output is the workspace's buffer.
  const cv::Mat big = scene(900), clear = scene(0);
  cv::Mat small;
  cv::resize(big, small, {97, 61}, 0, 0, cv::INTER_AREA);
  hsv::DehazeWorkspace reused;
  for (const cv::Mat* f : std::initializer_list<const cv::Mat*>{&big, &small, &clear, &big}) {
    hsv::DehazeWorkspace fresh;
    const cv::Mat expected = hsv::dehaze(*f, hsv::DehazeParams{}, fresh);
    const cv::Mat got = hsv::dehaze(*f, hsv::DehazeParams{}, reused);
    ASSERT_EQ(got.size(), f->size());
    EXPECT_EQ(got.data, reused.out.data);
    EXPECT_EQ(cv::countNonZero(got.reshape(1) != expected.reshape(1)), 0) << f->size();
  }
}
