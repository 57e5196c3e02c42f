// GHLD stage 2 (III-C): connected-domain cascade filtering.
#include "ghld/cascade.hpp"

#include <gtest/gtest.h>

using namespace horizon::ghld;

namespace {
// Hand-made segmentation: 0 = top band (sky), 1 = bottom (ground), 2 = an interior blob.
struct Scene {
  Segmentation seg;
  cv::Mat gray;
};
Scene make_scene(int sky_rows, uint8_t sky_i, uint8_t ground_i, uint8_t blob_i) {
  Scene s;
  const int W = 100, H = 80;
  s.seg.labels.create(H, W, CV_32S);
  s.gray.create(H, W, CV_8U);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      int l = y < sky_rows ? 0 : 1;
      if (x >= 40 && x < 70 && y >= 45 && y < 75) l = 2;  // does not touch the border
      s.seg.labels.at<int>(y, x) = l;
      s.gray.at<uint8_t>(y, x) = l == 0 ? sky_i : (l == 1 ? ground_i : blob_i);
    }
  s.seg.count = 3;
  return s;
}
}  // namespace

TEST(Cascade, PicksTheBrightLargeBorderComponent) {
  const Scene s = make_scene(30, 210, 60, 250);
  const auto r = cascade_filter(s.seg, s.gray, CascadeParams{});
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_EQ(r.sky.label, 0);
  EXPECT_EQ(r.sky.size, 30 * 100);
  EXPECT_NEAR(r.sky.centroid.y, 14.5, 1e-9);
  EXPECT_EQ(r.sky.border_pixels, 100 + 2 * 29);
  // eq. (3) by hand, the maxima over all components: size from the ground (8000 − 3000 − 900),
  // intensity from the blob (250), border pixels from the ground (bottom row + 2 × 49 side pixels).
  const double expected = (3000.0 / 4100.0 + 210.0 / 250.0 + 158.0 / 198.0) / 3.0;
  EXPECT_NEAR(r.sky.score, expected, 1e-9);
  EXPECT_EQ(r.components[2].border_pixels, 0);
}

TEST(Cascade, NoSurvivorMeansNoHorizonWithTheFilterNamed) {
  // The sky is only 5 rows (< 1/10 of the image): the size filter removes it, the intensity
  // filter then removes the dark ground, the last candidate; the reason names that filter.
  const Scene s = make_scene(5, 210, 60, 250);
  const auto r = cascade_filter(s.seg, s.gray, CascadeParams{});
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.reason.find("intensity filter"), std::string::npos) << r.reason;
}

TEST(Cascade, DarkerThanTheImageMeanIsNotSky) {
  const Scene s = make_scene(30, 40, 200, 100);  // "sky" darker than the ground
  const auto r = cascade_filter(s.seg, s.gray, CascadeParams{});
  // The bright ground is large, on the border and bright: the paper's filters take it.
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.sky.label, 1);
}

TEST(Cascade, ScoreOverSurvivorsRescuesASmallSkyAboveALargeDarkGround) {
  // 12 of 80 rows of sky: by the paper's maxima the dark ground (size, border) pulls the sky's
  // score under 0.6; normalised over the plausible candidates it is 1.
  const Scene s = make_scene(12, 230, 40, 60);
  CascadeParams p;
  EXPECT_FALSE(cascade_filter(s.seg, s.gray, p).found);
  p.score_over_survivors = true;
  const auto r = cascade_filter(s.seg, s.gray, p);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.sky.label, 0);
  EXPECT_NEAR(r.sky.score, 1.0, 1e-12);
}
