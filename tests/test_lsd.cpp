// LSD (Grompone von Gioi et al., IPOL 2012), GHLD's Algorithm 1 step 3: our implementation on
// straight steps and against OpenCV's on a rendered frame.
#include "ghld/lsd.hpp"
#include "horizon/attitude.hpp"
#include "test_util.hpp"

#include <opencv2/imgproc.hpp>

using namespace horizon;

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
    ghld::lsd_detect(test::half_plane_mask(s, truth), ghld::LsdParams{}, ws, segs);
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
      if (std::min(same, flipped) < 1.5) {
        ++matched;
        break;
      }
    }
  }
  EXPECT_GT(double(matched), 0.85 * longer) << matched << " of " << longer;
}
