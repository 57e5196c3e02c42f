// Roll and pitch from the line (III-E): the exact pinhole model, the paper's model (4)–(6),
// and the rectification (7)–(8).
#include "horizon/attitude.hpp"
#include "test_util.hpp"

using namespace horizon;

namespace {
double roll_err(double a, double b) { return std::fabs(wrap_deg_180(a - b)); }
cv::Point2d sky_point(const Line& l, cv::Size s) {  // a point well inside the sky, for centroids
  cv::Point2d p1, p2;
  clip_to_image(l, s, p1, p2);
  return 0.5 * (p1 + p2) + 40.0 * cv::Point2d(l.a, l.b);
}
}  // namespace

TEST(Attitude, PinholeRoundTripAllQuadrantsUpsideDownAndNinety) {
  const CameraModel cam = test::test_camera();
  for (double roll : {-179.0, -135.0, -90.0, -60.0, -1.0, 0.0, 30.0, 90.0, 120.0, 180.0})
    for (double pitch : {-20.0, 0.0, 12.0}) {
      const Line l = line_from_attitude({roll, pitch}, cam);
      ASSERT_TRUE(l.valid());
      const Attitude a = attitude_from_line(l, cam);
      EXPECT_LT(roll_err(a.roll_deg, roll), 1e-9) << roll << "," << pitch;
      EXPECT_NEAR(a.pitch_deg, pitch, 1e-9) << roll << "," << pitch;
      EXPECT_GT(a.roll_deg, -180.0);
      EXPECT_LE(a.roll_deg, 180.0);
    }
}

TEST(Attitude, SignConventions) {
  const CameraModel cam = test::test_camera();
  // Right wing down (roll > 0): the horizon's right end rises in the image (y decreases).
  cv::Point2d p1, p2;
  ASSERT_TRUE(clip_to_image(line_from_attitude({20, 0}, cam), cam.size, p1, p2));
  EXPECT_LT(p2.y, p1.y);
  // Nose up (pitch > 0): the horizon moves down in the image.
  const Line up = line_from_attitude({0, 10}, cam);
  EXPECT_GT(-up.c / up.b, cam.cy);
  // Level: the horizon through the principal point, sky above.
  const Line level = line_from_attitude({0, 0}, cam);
  EXPECT_NEAR(level.signed_distance({cam.cx, cam.cy}), 0, 1e-9);
  EXPECT_GT(level.signed_distance({cam.cx, 0}), 0);
}

TEST(Attitude, PaperModelRollDisambiguationInAllQuadrants) {
  const CameraModel cam = test::test_camera();
  for (double roll : {-170.0, -135.0, -90.0, -45.0, -5.0, 0.0, 5.0, 45.0, 90.0, 135.0, 180.0}) {
    const Line l = line_from_attitude({roll, 0}, cam);
    const Attitude a = attitude_paper_model(l, sky_point(l, cam.size), cam.size, cam.vfov_deg());
    EXPECT_LT(roll_err(a.roll_deg, roll), 1e-6) << "roll " << roll;
  }
}

TEST(Attitude, PaperModelPitchDegradesWithRoll) {
  const CameraModel cam = test::test_camera();
  auto paper_pitch_err = [&](double roll, double pitch) {
    const Line l = line_from_attitude({roll, pitch}, cam);
    return std::fabs(attitude_paper_model(l, sky_point(l, cam.size), cam.size, cam.vfov_deg()).pitch_deg - pitch);
  };
  EXPECT_LT(paper_pitch_err(0, 0), 1e-6);
  EXPECT_LT(paper_pitch_err(0, 8), 1.0);                     // eq. (6) is linear in the image, tan() is not
  EXPECT_GT(paper_pitch_err(45, 8), paper_pitch_err(0, 8));  // Fig. 8: the error grows with roll
  EXPECT_GT(paper_pitch_err(60, 8), paper_pitch_err(30, 8));
  // The pinhole model has no such error.
  const Line l = line_from_attitude({60, 8}, cam);
  EXPECT_NEAR(attitude_from_line(l, cam).pitch_deg, 8, 1e-9);
}

TEST(Attitude, RectificationOfAMisalignedCamera) {
  CameraModel cam = test::test_camera();
  const double d2r = CV_PI / 180;
  // Camera mounted 4° nose-up and rolled 2° right in the body.
  cam.R_body_cam = rot_x(2 * d2r) * rot_y(4 * d2r) * CameraModel::nominal_R_body_cam();
  const MountingAngles m = mounting_angles_xyz(cam.R_body_cam);
  EXPECT_NEAR(m.roll_deg, 2, 1e-9);
  EXPECT_NEAR(m.pitch_deg, 4, 1e-9);
  EXPECT_NEAR(m.yaw_deg, 0, 1e-9);
  const Attitude body{10, -3};
  const Line l = line_from_attitude(body, cam);
  // Exact: the rotation is removed inside attitude_from_line.
  const Attitude exact = attitude_from_line(l, cam);
  EXPECT_NEAR(exact.roll_deg, body.roll_deg, 1e-9);
  EXPECT_NEAR(exact.pitch_deg, body.pitch_deg, 1e-9);
  // The paper's subtraction (8), applied to what the nominal model sees: close, not exact.
  CameraModel nominal = cam;
  nominal.R_body_cam = CameraModel::nominal_R_body_cam();
  const Attitude seen = attitude_from_line(l, nominal);
  EXPECT_GT(std::fabs(seen.pitch_deg - body.pitch_deg), 3.0);
  const Attitude rect = rectify_paper(seen, m);
  EXPECT_NEAR(rect.roll_deg, body.roll_deg, 0.5);
  EXPECT_NEAR(rect.pitch_deg, body.pitch_deg, 0.5);
}

TEST(Attitude, WrapDeg) {
  EXPECT_DOUBLE_EQ(wrap_deg_180(180), 180);
  EXPECT_DOUBLE_EQ(wrap_deg_180(-180), 180);
  EXPECT_DOUBLE_EQ(wrap_deg_180(190), -170);
  EXPECT_DOUBLE_EQ(wrap_deg_180(-540), 180);
  EXPECT_DOUBLE_EQ(wrap_deg_180(45), 45);
}
