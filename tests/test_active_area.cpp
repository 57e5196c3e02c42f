// The active area: bars found in pairs and left out of detection; frames without bars untouched.
#include "horizon/attitude.hpp"
#include "horizon/pipeline.hpp"
#include "image/active_area.hpp"
#include "test_util.hpp"

#include <opencv2/imgproc.hpp>

using namespace horizon;

namespace {
cv::Mat rendered(cv::Size s, const Attitude& a) {
  return render_forward(test::test_camera(s), a, 20, {0, 0}, test::clean_scene(4)).bgr;
}
cv::Mat padded(const cv::Mat& img, int top, int bottom, int left, int right, cv::Scalar colour) {
  cv::Mat out;
  cv::copyMakeBorder(img, out, top, bottom, left, right, cv::BORDER_CONSTANT, colour);
  return out;
}
}  // namespace

TEST(ActiveArea, FramesWithoutBarsAreWhole) {
  const cv::Mat img = rendered({480, 300}, {10, 3});
  EXPECT_EQ(find_active_area(img), cv::Rect(0, 0, 480, 300));
  // An overexposed sky fills the top rows with one value: one strip is not a pair of bars.
  cv::Mat sky = img.clone();
  sky(cv::Rect(0, 0, 480, 40)).setTo(cv::Scalar(255, 255, 255));
  EXPECT_EQ(find_active_area(sky), cv::Rect(0, 0, 480, 300));
  // A constant frame has no active area to find: it stays whole (and the detector abstains).
  EXPECT_EQ(find_active_area(cv::Mat(60, 80, CV_8UC3, cv::Scalar(0, 0, 0))), cv::Rect(0, 0, 80, 60));
}

TEST(ActiveArea, PillarboxAndLetterboxBarsWithNoiseAndAGlyph) {
  const cv::Mat img = rendered({400, 300}, {-15, 2});
  cv::Mat pillar = padded(img, 0, 0, 41, 92, {3, 3, 3});
  cv::Mat noise(pillar.size(), CV_16SC3);
  cv::randn(noise, 0, 3);
  cv::Mat noisy;
  pillar.convertTo(noisy, CV_16SC3);
  noisy += noise;
  noisy.convertTo(pillar, CV_8UC3);
  cv::putText(pillar, "12.4V", {2, 150}, cv::FONT_HERSHEY_PLAIN, 0.8, {255, 255, 255});  // a glyph over a bar
  EXPECT_EQ(find_active_area(pillar), cv::Rect(41, 0, 400, 300));
  const cv::Mat letter = padded(img, 30, 22, 0, 0, {90, 120, 110});
  EXPECT_EQ(find_active_area(letter), cv::Rect(0, 30, 400, 300));
  // Bars of two colours are not a pair.
  cv::Mat mixed = padded(img, 0, 0, 40, 40, {0, 0, 0});
  mixed(cv::Rect(440, 0, 40, 300)).setTo(cv::Scalar(200, 200, 200));
  EXPECT_EQ(find_active_area(mixed), cv::Rect(0, 0, 480, 300));
}

TEST(ActiveArea, PipelineReportsTheFullFrameAndIgnoresTheBarEdge) {
  const Attitude truth{18, -2};
  const cv::Mat img = rendered({400, 300}, truth);
  const int left = 45, right = 88;
  const cv::Mat frame = padded(img, 0, 0, left, right, {0, 0, 0});
  PipelineOptions o;
  CameraModel cam = test::test_camera({400, 300});
  cam.size = frame.size();
  cam.cx += left;
  o.camera = cam;
  o.altitude_m = SceneParams{}.altitude_m;  // the renderer's Earth is round
  Pipeline pipe(o);
  const FrameResult r = pipe.process(frame);
  ASSERT_TRUE(r.has_attitude) << r.detection.reason;
  EXPECT_EQ(r.detection.active_area_px, cv::Rect(left, 0, 400, 300));
  EXPECT_NEAR(r.attitude.roll_deg, truth.roll_deg, 0.1);
  EXPECT_NEAR(r.attitude.pitch_deg, truth.pitch_deg, 0.1);
  // The line is in the full frame's pixels: the true horizon under the padded camera.
  const Line expected = dipped_line_from_attitude(truth, cam, horizon_dip_deg(*o.altitude_m));
  EXPECT_LT(std::fabs(r.detection.line.signed_distance({left + 200.0, 150.0}) -
                      expected.signed_distance({left + 200.0, 150.0})),
            1.0);
  for (const auto& p : r.detection.boundary_px) {
    EXPECT_GE(p.x, left - 1);
    EXPECT_LE(p.x, left + 400);
  }
}

TEST(ActiveArea, AFoundAreaHoldsUntilTheBarsChange) {
  const cv::Mat img = rendered({400, 300}, {-8, 3});
  const cv::Mat pillar = padded(img, 0, 0, 40, 40, {0, 0, 0});  // 480 × 300
  const cv::Rect a = find_active_area(pillar);
  ASSERT_EQ(a, cv::Rect(40, 0, 400, 300));
  EXPECT_TRUE(active_area_holds(pillar, a));
  // The same size without bars, with wider bars, with narrower bars: search again.
  EXPECT_FALSE(active_area_holds(rendered({480, 300}, {-8, 3}), a));
  cv::Mat narrow_img;
  cv::resize(img, narrow_img, {380, 300});
  EXPECT_FALSE(active_area_holds(padded(narrow_img, 0, 0, 50, 50, {0, 0, 0}), a));
  cv::Mat wide_img;
  cv::resize(img, wide_img, {420, 300});
  EXPECT_FALSE(active_area_holds(padded(wide_img, 0, 0, 30, 30, {0, 0, 0}), a));
  // Bars of another colour leave the same area; letterbox bars appearing do not.
  EXPECT_TRUE(active_area_holds(padded(img, 0, 0, 40, 40, {90, 90, 90}), a));
  cv::Mat boxed = pillar.clone();
  boxed.rowRange(0, 12).setTo(cv::Scalar(0, 0, 0));
  boxed.rowRange(288, 300).setTo(cv::Scalar(0, 0, 0));
  EXPECT_FALSE(active_area_holds(boxed, a));
  // A whole frame holds while its edges do not start a pair of bars.
  const cv::Mat whole = rendered({480, 300}, {5, 1});
  EXPECT_TRUE(active_area_holds(whole, cv::Rect(0, 0, 480, 300)));
  EXPECT_FALSE(active_area_holds(pillar, cv::Rect(0, 0, 480, 300)));
}

TEST(ActiveArea, APipelineFollowsBarsThatChangeWithinASequence) {
  const cv::Mat img = rendered({400, 300}, {12, -1});
  cv::Mat small;
  cv::resize(img, small, {480, 270});
  const cv::Mat pillar = padded(img, 0, 0, 40, 40, {0, 0, 0});       // 480 × 300
  const cv::Mat letter = padded(small, 15, 15, 0, 0, {20, 20, 20});  // 480 × 300
  const cv::Mat whole = rendered({480, 300}, {12, -1});
  Pipeline pipe(PipelineOptions{});
  for (int i = 0; i < 3; ++i) EXPECT_EQ(pipe.process(pillar).detection.active_area_px, cv::Rect(40, 0, 400, 300));
  EXPECT_EQ(pipe.process(letter).detection.active_area_px, cv::Rect(0, 15, 480, 270));
  EXPECT_EQ(pipe.process(whole).detection.active_area_px, cv::Rect());  // the whole frame
  EXPECT_EQ(pipe.process(pillar).detection.active_area_px, cv::Rect(40, 0, 400, 300));
  PipelineOptions bad;
  bad.active_area_recheck_frames = 0;
  EXPECT_THROW(Pipeline{bad}, Error);
}
