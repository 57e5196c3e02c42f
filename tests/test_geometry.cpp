// Lines in the image: construction, orientation, clipping, areas, resolution maps.
#include "horizon/attitude.hpp"
#include "horizon/types.hpp"

#include <gtest/gtest.h>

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
