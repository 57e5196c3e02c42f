// The camera model: YAML readers, scaling, validation, distortion.
#include "horizon/attitude.hpp"
#include "horizon/camera.hpp"
#include "test_util.hpp"

#include <fstream>
#include <iterator>

using namespace horizon;

namespace {
std::string write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}
std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST(Camera, FromHfov) {
  const CameraModel c = CameraModel::from_hfov({480, 300}, 73.3);
  EXPECT_NEAR(c.hfov_deg(), 73.3, 1e-9);
  EXPECT_DOUBLE_EQ(c.cx, 239.5);
  EXPECT_DOUBLE_EQ(c.cy, 149.5);
  EXPECT_DOUBLE_EQ(c.fx, c.fy);
  EXPECT_THROW(CameraModel::from_hfov({480, 300}, -5), Error);
  EXPECT_THROW(CameraModel::from_hfov({480, 300}, std::nan("")), Error);
  EXPECT_THROW(CameraModel::from_hfov({0, 300}, 60), Error);
}

TEST(Camera, RosCameraInfo) {
  test::TempDir d("ros");
  const auto path = write(d.path / "cam.yaml", R"(image_width: 640
image_height: 480
camera_name: test
camera_matrix:
  rows: 3
  cols: 3
  data: [417.4831, 0, 327.8796, 0, 417.5472, 214.3221, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.1, 0.02, 0.001, -0.002, 0]
)");
  const CameraModel c = CameraModel::from_yaml(path);
  EXPECT_EQ(c.size, cv::Size(640, 480));
  EXPECT_DOUBLE_EQ(c.fx, 417.4831);
  EXPECT_DOUBLE_EQ(c.cy, 214.3221);
  EXPECT_DOUBLE_EQ(c.dist[0], -0.1);
  EXPECT_TRUE(c.has_distortion());
  EXPECT_FALSE(c.has_calibrated_rotation);
  // Round trip through the writer.
  c.write_camera_info((d.path / "out.yaml").string());
  const CameraModel c2 = CameraModel::from_yaml((d.path / "out.yaml").string());
  EXPECT_NEAR(c2.fy, c.fy, 1e-9);
  EXPECT_NEAR(c2.dist[3], c.dist[3], 1e-12);
}

TEST(Camera, KalibrCamchainWithRotation) {
  test::TempDir d("kalibr");
  // T_cam_imu for a camera looking along body x, pitched 3° up: R_cam_imu = (Ry(3°)·R_nominal)ᵀ.
  const cv::Matx33d R_body_cam = rot_y(3 * CV_PI / 180) * CameraModel::nominal_R_body_cam();
  const cv::Matx33d R = R_body_cam.t();
  char buf[1024];
  std::snprintf(buf, sizeof buf, R"(cam0:
  camera_model: pinhole
  intrinsics: [1290.0, 1291.0, 959.5, 599.5]
  distortion_model: radtan
  distortion_coeffs: [-0.05, 0.01, 0.0, 0.0]
  resolution: [1920, 1200]
  T_cam_imu:
  - [%.12f, %.12f, %.12f, 0.01]
  - [%.12f, %.12f, %.12f, 0.0]
  - [%.12f, %.12f, %.12f, 0.02]
  - [0.0, 0.0, 0.0, 1.0]
)",
                R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  const CameraModel c = CameraModel::from_yaml(write(d.path / "camchain.yaml", buf));
  EXPECT_EQ(c.size, cv::Size(1920, 1200));
  EXPECT_TRUE(c.has_calibrated_rotation);
  EXPECT_NEAR(mounting_angles_xyz(c.R_body_cam).pitch_deg, 3.0, 1e-6);
  // Scaled to the processing size: K scales, the pixel-centre origin is kept.
  const CameraModel s = c.scaled_to({480, 300});
  EXPECT_NEAR(s.fx, 1290.0 / 4, 1e-9);
  EXPECT_NEAR(s.cx, (959.5 + 0.5) / 4 - 0.5, 1e-9);
  EXPECT_THROW(c.scaled_to({480, 480}), Error);  // another aspect ratio is a crop
}

namespace {
// A Kalibr camchain whose T_cam_imu is R_cam_imu (translation zero).
std::string camchain_with(const cv::Matx33d& R) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, R"(cam0:
  camera_model: pinhole
  intrinsics: [400.0, 400.0, 239.5, 149.5]
  distortion_model: radtan
  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]
  resolution: [480, 300]
  T_cam_imu:
  - [%.12f, %.12f, %.12f, 0.0]
  - [%.12f, %.12f, %.12f, 0.0]
  - [%.12f, %.12f, %.12f, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
)",
                R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  return buf;
}
}  // namespace

// The same mounting calibrated against an FRD and an FLU IMU: auto tells them apart and gives one
// R_body_cam; forcing the wrong frame is the 180° roll the issue warns of; a camera looking
// straight down leaves auto nothing to tell them by.
TEST(Camera, KalibrImuFrameFrdOrFluNeverASilentFlip) {
  test::TempDir d("imuframe");
  const cv::Matx33d R_body_cam = rot_y(5 * CV_PI / 180) * CameraModel::nominal_R_body_cam();
  const cv::Matx33d R_flu_frd(1, 0, 0, 0, -1, 0, 0, 0, -1);
  const auto frd = write(d.path / "frd.yaml", camchain_with(R_body_cam.t()));
  const auto flu = write(d.path / "flu.yaml", camchain_with((R_flu_frd * R_body_cam).t()));
  const CameraModel a = CameraModel::from_yaml(frd), b = CameraModel::from_yaml(flu);
  EXPECT_EQ(a.imu_frame, ImuFrame::kFrd);
  EXPECT_EQ(b.imu_frame, ImuFrame::kFlu);
  EXPECT_LT(cv::norm(a.R_body_cam - R_body_cam), 1e-9);
  EXPECT_LT(cv::norm(b.R_body_cam - R_body_cam), 1e-9);
  EXPECT_NEAR(mounting_angles_xyz(b.R_body_cam).pitch_deg, 5.0, 1e-6);
  const CameraModel forced = CameraModel::from_yaml(flu, ImuFrame::kFrd);
  EXPECT_NEAR(std::fabs(mounting_angles_xyz(forced.R_body_cam).roll_deg), 180.0, 1e-6);
  EXPECT_LT(cv::norm(CameraModel::from_yaml(flu, ImuFrame::kFlu).R_body_cam - R_body_cam), 1e-9);
  // Looking straight down (the image's down axis along body −x): auto refuses, and names the option.
  const cv::Matx33d down = rot_y(-90 * CV_PI / 180) * CameraModel::nominal_R_body_cam();
  const auto nadir = write(d.path / "nadir.yaml", camchain_with(down.t()));
  try {
    CameraModel::from_yaml(nadir);
    ADD_FAILURE() << "a nadir camera's IMU frame cannot be told";
  } catch (const Error& e) { EXPECT_NE(std::string(e.what()).find("--imu-frame"), std::string::npos) << e.what(); }
  EXPECT_NO_THROW(CameraModel::from_yaml(nadir, ImuFrame::kFrd));
}

TEST(Camera, BadFilesAndValuesAreClearErrors) {
  test::TempDir d("bad");
  EXPECT_THROW(CameraModel::from_yaml((d.path / "missing.yaml").string()), Error);
  const auto nan_path =
      write(d.path / "nan.yaml",
            "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [.nan, 0, 320, 0, 400, 240, 0, 0, 1]\n");
  try {
    CameraModel::from_yaml(nan_path);
    FAIL() << "NaN focal length accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nan.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("focal"), std::string::npos) << e.what();
  }
  const auto neg =
      write(d.path / "neg.yaml",
            "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [-400, 0, 320, 0, 400, 240, 0, 0, 1]\n");
  EXPECT_THROW(CameraModel::from_yaml(neg), Error);
  // Plausibility: a field of view within (1°, 179°) and the principal point in or near the image.
  for (const char* K : {"[1e300, 0, 320, 0, 1e300, 240, 0, 0, 1]", "[0.5, 0, 320, 0, 0.5, 240, 0, 0, 1]",
                        "[400, 0, 1e9, 0, 400, 240, 0, 0, 1]", "[400, 0, 320, 0, 400, -900, 0, 0, 1]"}) {
    const auto path = write(d.path / "implausible.yaml",
                            std::string("image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: ") + K + "\n");
    EXPECT_THROW(CameraModel::from_yaml(path), Error) << K;
  }
  const auto huge =
      write(d.path / "huge.yaml",
            "cam0:\n  camera_model: pinhole\n  intrinsics: [400, 400, 320, 240]\n  resolution: [1, 1e10]\n");
  try {
    CameraModel::from_yaml(huge);
    FAIL() << "a resolution of 1e10 accepted";
  } catch (const Error& e) { EXPECT_NE(std::string(e.what()).find("resolution"), std::string::npos) << e.what(); }
  const auto junk = write(d.path / "junk.yaml", "just: [a, list\n");
  EXPECT_THROW(CameraModel::from_yaml(junk), Error);
  const auto other = write(d.path / "other.yaml", "foo: 1\n");
  EXPECT_THROW(CameraModel::from_yaml(other), Error);
}

// The camera file says what the sensor sees (the sky's side): read from ROS camera_info and from a
// Kalibr camchain's cam0, written back, absent from a file that does not say, and refused with
// the file and the known bands when it names another.
TEST(Camera, TheSpectralBandIsReadWrittenAndChecked) {
  test::TempDir d("band");
  const std::string ros =
      "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [400, 0, 320, 0, 400, 240, 0, 0, 1]\n";
  EXPECT_EQ(CameraModel::from_yaml(write(d.path / "plain.yaml", ros)).band, SpectralBand::kUnknown);
  const CameraModel thermal = CameraModel::from_yaml(write(d.path / "thermal.yaml", ros + "spectral_band: thermal\n"));
  EXPECT_EQ(thermal.band, SpectralBand::kThermal);
  thermal.write_camera_info((d.path / "back.yaml").string());
  EXPECT_EQ(CameraModel::from_yaml((d.path / "back.yaml").string()).band, SpectralBand::kThermal);
  CameraModel::from_yaml(write(d.path / "plain.yaml", ros)).write_camera_info((d.path / "plain_back.yaml").string());
  EXPECT_EQ(read_text(d.path / "plain_back.yaml").find("spectral_band"), std::string::npos);
  const auto kalibr = write(d.path / "kalibr.yaml",
                            "cam0:\n  camera_model: pinhole\n  intrinsics: [400, 400, 320, 240]\n  resolution: [640, "
                            "480]\n  spectral_band: visible\n");
  EXPECT_EQ(CameraModel::from_yaml(kalibr).band, SpectralBand::kVisible);
  try {
    CameraModel::from_yaml(write(d.path / "swir.yaml", ros + "spectral_band: infrared\n"));
    FAIL() << "an unknown band accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("swir.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("'infrared'"), std::string::npos) << what;
    EXPECT_NE(what.find("visible, thermal"), std::string::npos) << what;
  }
}

// Coefficients without their model could be a fisheye's read as a pinhole's; coefficients that
// fold the image over have no inverse at its border (both found by fuzz_camera_yaml).
TEST(Camera, UnnamedOrFoldingDistortionIsRefused) {
  test::TempDir d("fold");
  const std::string K =
      "image_width: 96\nimage_height: 60\ncamera_matrix:\n  data: [34.4, 0, 47.5, 0, 34.4, 29.5, 0, 0, 1]\n";
  const auto unnamed = write(d.path / "unnamed.yaml", K + "distortion_coefficients:\n  data: [0.01, 0, 0, 0]\n");
  try {
    CameraModel::from_yaml(unnamed);
    FAIL() << "coefficients without a model accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unnamed.yaml: distortion_coefficients without a distortion_model"),
              std::string::npos)
        << e.what();
  }
  const auto zeros = write(d.path / "zeros.yaml", K + "distortion_coefficients:\n  data: [0, 0, 0, 0, 0]\n");
  EXPECT_FALSE(CameraModel::from_yaml(zeros).has_distortion());
  const auto fold = write(d.path / "fold.yaml",
                          K + "distortion_model: plumb_bob\ndistortion_coefficients:\n  data: [0, 0, 0, 4, 0]\n");
  try {
    CameraModel::from_yaml(fold);
    FAIL() << "a folding lens accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fold.yaml: the plumb_bob distortion coefficients cannot be inverted"),
              std::string::npos)
        << e.what();
  }
  // Strong barrel lenses (an action camera's plumb_bob, 1080p) invert over their frame. With k2 too
  // small for k1 the model's distorted radius peaks at 0.78 (normalised) and the frame reaches
  // 1.25: most of it has no ray.
  CameraModel wide = CameraModel::from_hfov({1920, 1080}, 120);
  wide.fx = wide.fy = 880;
  wide.dist = {-0.27, 0.08, 0, 0, 0};
  EXPECT_NO_THROW(wide.validate());
  wide.dist = {-0.2, 0.02, 0, 0, 0};
  EXPECT_NO_THROW(wide.validate());
  wide.dist = {-0.27, 0.02, 0, 0, 0};
  EXPECT_THROW(wide.validate(), Error);
}

TEST(Camera, DistortionRoundTrip) {
  CameraModel c = CameraModel::from_hfov({640, 480}, 90);
  c.dist = {-0.25, 0.08, 0.001, -0.0005, 0};
  for (cv::Point2d p : {cv::Point2d(10, 12), cv::Point2d(320, 240), cv::Point2d(600, 50), cv::Point2d(100, 470)}) {
    const cv::Point2d ideal = c.undistort_points({p})[0];
    const cv::Point2d back = c.distort_point(ideal);
    EXPECT_NEAR(back.x, p.x, 1e-3);
    EXPECT_NEAR(back.y, p.y, 1e-3);
  }
}

// A ray's raw pixel: the distortion of its pinhole pixel while the radial map still grows, and
// nothing past the fold (k1 alone: the distorted radius r·(1 + k1·r²) peaks at r = 1/√(3|k1|)),
// behind the lens, or past a fisheye's 90°.
TEST(Camera, RaysProjectUntilTheLensModelFolds) {
  CameraModel c = CameraModel::from_hfov({640, 480}, 90);
  c.dist = {-0.3, 0, 0, 0, 0};
  const double fold = 1.0 / std::sqrt(0.9);
  for (double r : {0.2, 0.6, 0.95 * fold}) {
    const auto p = c.project_ray({r, 0.0, 1.0});
    ASSERT_TRUE(p) << r;
    EXPECT_NEAR(p->x, c.distort_point({c.fx * r + c.cx, c.cy}).x, 1e-9);
  }
  EXPECT_FALSE(c.project_ray({1.05 * fold, 0.0, 1.0}));
  EXPECT_FALSE(c.project_ray({2.0, 0.0, 1.0}));  // would land back inside the frame
  const double folded_x = c.distort_point({c.fx * 2.0 + c.cx, c.cy}).x;
  EXPECT_TRUE(folded_x > 0 && folded_x < 640) << folded_x;
  EXPECT_FALSE(c.project_ray({0.1, 0.0, -1.0}));
  const CameraModel f = CameraModel::fisheye_from_hfov({480, 300}, 150);
  ASSERT_TRUE(f.project_ray({std::tan(80 * kPi / 180), 0.0, 1.0}));
  EXPECT_NEAR(f.project_ray({std::tan(80 * kPi / 180), 0.0, 1.0})->x - f.cx, f.fx * 80 * kPi / 180, 1e-6);
  EXPECT_FALSE(f.project_ray({1.0, 0.0, 0.0}));
}

TEST(Camera, FisheyeFromRosAndKalibr) {
  test::TempDir d("fisheye");
  const auto ros =
      write(d.path / "ros.yaml",
            "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [210, 0, 321, 0, 211, 239, 0, 0, "
            "1]\ndistortion_model: equidistant\ndistortion_coefficients:\n  data: [0.02, -0.01, 0.003, "
            "-0.0005]\n");
  const CameraModel a = CameraModel::from_yaml(ros);
  EXPECT_EQ(a.lens, LensModel::kEquidistant);
  EXPECT_DOUBLE_EQ(a.dist[0], 0.02);
  EXPECT_DOUBLE_EQ(a.dist[3], -0.0005);
  EXPECT_TRUE(a.has_distortion());
  const auto kalibr =
      write(d.path / "kalibr.yaml",
            "cam0:\n  camera_model: pinhole\n  intrinsics: [210, 211, 321, 239]\n  resolution: [640, 480]\n"
            "  distortion_model: equidistant\n  distortion_coeffs: [0.02, -0.01, 0.003, -0.0005]\n");
  const CameraModel b = CameraModel::from_yaml(kalibr);
  EXPECT_EQ(b.lens, LensModel::kEquidistant);
  EXPECT_DOUBLE_EQ(b.dist[2], 0.003);
  // Written back (what simulate writes) and read again.
  a.write_camera_info((d.path / "back.yaml").string());
  const CameraModel c = CameraModel::from_yaml((d.path / "back.yaml").string());
  EXPECT_EQ(c.lens, LensModel::kEquidistant);
  EXPECT_DOUBLE_EQ(c.dist[1], -0.01);
  // A model we do not support is refused, naming the ones we do.
  const auto other = write(d.path / "other.yaml",
                           "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [210, 0, 321, 0, 211, 239, 0, "
                           "0, 1]\ndistortion_model: fov\ndistortion_coefficients:\n  data: [0.9]\n");
  try {
    CameraModel::from_yaml(other);
    FAIL() << "the fov model accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("equidistant"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("plumb_bob"), std::string::npos) << e.what();
  }
}

TEST(Camera, FisheyeProjectionRoundTripAndFieldOfView) {
  const CameraModel c = CameraModel::fisheye_from_hfov({480, 300}, 150);
  EXPECT_NEAR(c.hfov_deg(), 150.0, 1e-6);
  // r = f·θ: a ray 60° off the axis lands f·π/3 from the centre.
  const cv::Point2d ideal(c.cx + c.fx * std::tan(60 * kRadPerDeg), c.cy);
  EXPECT_NEAR(c.distort_point(ideal).x - c.cx, c.fx * kPi / 3, 1e-9);
  CameraModel k = c;
  k.dist = {0.03, -0.01, 0.002, 0, 0};
  for (cv::Point2d p : {cv::Point2d(10, 150), cv::Point2d(240, 150), cv::Point2d(400, 40), cv::Point2d(100, 290)}) {
    const cv::Point2d back = k.distort_point(k.undistort_points({p})[0]);
    EXPECT_NEAR(back.x, p.x, 1e-6);
    EXPECT_NEAR(back.y, p.y, 1e-6);
  }
}
