// The renderer's stress views have exact truth: thin skies, views without a horizon, letterbox
// bars with the camera model of the padded frame, an OSD, JPEG frames.
#include "horizon/attitude.hpp"
#include "horizon/eval.hpp"
#include "horizon/sim.hpp"
#include "test_util.hpp"

#include <opencv2/imgcodecs.hpp>

using namespace horizon;
namespace fs = std::filesystem;

namespace {
SimOptions small_set(Views views, uint64_t seed) {
  SimOptions o;
  o.frames = 6;
  o.seed = seed;
  o.size = {240, 150};
  o.views = views;
  o.scene.supersample = 1;
  return o;
}

double mask_fraction(const fs::path& root, const SimTruth& t) {
  const cv::Mat m = cv::imread((root / "masks" / "sky" / (fs::path(t.filename).stem().string() + ".png")).string(),
                               cv::IMREAD_GRAYSCALE);
  return double(cv::countNonZero(m)) / double(m.total());
}
}  // namespace

TEST(Sim, ThinSkyViewsLeaveTwoToTenPercentSky) {
  test::TempDir d("thin");
  const auto rows = simulate_dataset(d.path.string(), small_set(Views::kThinSky, 3));
  for (const auto& t : rows) {
    ASSERT_TRUE(t.has_horizon) << t.filename;
    const double f = mask_fraction(d.path, t);
    EXPECT_GE(f, 0.015) << t.filename;  // the mask samples pixel centres: a little slack
    EXPECT_LE(f, 0.105) << t.filename;
  }
}

TEST(Sim, NoHorizonViewsAreGroundOnlyAndSkyOnly) {
  test::TempDir d("nohorizon");
  const auto rows = simulate_dataset(d.path.string(), small_set(Views::kNoHorizon, 4));
  for (const auto& t : rows) {
    EXPECT_FALSE(t.has_horizon) << t.filename;
    EXPECT_EQ(mask_fraction(d.path, t), t.frame % 2 == 0 ? 0.0 : 1.0) << t.filename;
  }
  const auto labels = read_labels((d.path / "label.csv").string());
  for (const auto& l : labels) EXPECT_FALSE(l.has_horizon);
}

TEST(Sim, LetterboxPadsTo16By9AndTheCameraFileDescribesThePaddedFrame) {
  test::TempDir d("letterbox");
  SimOptions o = small_set(Views::kRandom, 5);
  o.letterbox = true;
  o.osd = true;
  o.jpeg_quality = 80;
  const auto rows = simulate_dataset(d.path.string(), o);
  const CameraModel cam = CameraModel::from_yaml((d.path / "camera.yaml").string());
  EXPECT_NEAR(double(cam.size.width) / cam.size.height, 16.0 / 9.0, 0.01);
  EXPECT_EQ(cam.size.height, 150);
  for (const auto& t : rows) {
    ASSERT_EQ(fs::path(t.filename).extension(), ".jpg");
    const cv::Mat img = cv::imread((d.path / "images" / t.filename).string());
    ASSERT_EQ(img.size(), cam.size);
    // The true horizon of the padded frame is the attitude's line under the padded camera.
    const Line expected = line_from_attitude(t.attitude, cam);
    if (!t.has_horizon) continue;
    const LineErrors e = line_errors(t.horizon, expected, cam.size);
    EXPECT_LT(e.angle_deg, 1e-6);
    EXPECT_LT(e.rho_px, 1e-6);
  }
  // The bars: the first and last columns (pillarbox at 16:10) are one constant colour.
  const cv::Mat img = cv::imread((d.path / "images" / rows[0].filename).string());
  cv::Scalar mean, sd;
  cv::meanStdDev(img.col(0), mean, sd);
  EXPECT_LT(sd[0] + sd[1] + sd[2], 6.0);  // JPEG ringing only
}

TEST(Sim, RandomViewsAreUnchangedByTheNewOptions) {
  // The default set draws the same attitudes as before the stress views existed.
  test::TempDir a("views_a"), b("views_b");
  const auto r1 = simulate_dataset(a.path.string(), small_set(Views::kRandom, 9));
  SimOptions o = small_set(Views::kRandom, 9);
  o.osd = true;  // drawing does not consume the attitude stream
  const auto r2 = simulate_dataset(b.path.string(), o);
  ASSERT_EQ(r1.size(), r2.size());
  for (size_t i = 0; i < r1.size(); ++i) {
    EXPECT_EQ(r1[i].attitude.roll_deg, r2[i].attitude.roll_deg);
    EXPECT_EQ(r1[i].attitude.pitch_deg, r2[i].attitude.pitch_deg);
  }
}
