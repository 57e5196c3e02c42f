// Bad input gets a clear error naming it, or has_horizon = 0; never a crash or a made-up line.
#include "horizon/detector.hpp"
#include "horizon/frame_source.hpp"
#include "horizon/image.hpp"
#include "horizon/pipeline.hpp"
#include "io/image_header.hpp"
#include "test_util.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>

using namespace horizon;

namespace {
cv::Mat rendered(double roll = 10, double pitch = 2, cv::Size size = {480, 300}) {
  return render_forward(test::test_camera(size), {roll, pitch}, 0, {0, 0}, test::clean_scene()).bgr;
}
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) { return e.what(); }
  return "";
}
}  // namespace

TEST(BadInput, ImageConversions) {
  const cv::Mat bgr = rendered();
  cv::Mat grey, rgba, deep, flt;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2BGRA);
  bgr.convertTo(deep, CV_16UC3, 257.0);
  bgr.convertTo(flt, CV_32FC3, 1.0 / 255);
  for (const cv::Mat& m : {grey, rgba, deep, flt}) {
    const cv::Mat c = to_bgr8(m);
    EXPECT_EQ(c.type(), CV_8UC3);
    EXPECT_EQ(c.size(), bgr.size());
  }
  // A radiometric frame spans a few hundred counts: the stretch spreads it over the grey levels
  // and keeps its order (a fixed 1/257 would leave it within two grey levels).
  cv::Mat radiometric;
  bgr.convertTo(radiometric, CV_16UC3, 2.0, 7000.0);
  const cv::Mat back = to_bgr8(radiometric);
  double lo = 0, hi = 0;
  cv::minMaxLoc(back.reshape(1), &lo, &hi);
  EXPECT_LE(lo, 5);
  EXPECT_GE(hi, 250);
  cv::Mat a, b;
  bgr.reshape(1).convertTo(a, CV_64F);
  back.reshape(1).convertTo(b, CV_64F);
  cv::Scalar ma, sa, mb, sb;
  cv::meanStdDev(a, ma, sa);
  cv::meanStdDev(b, mb, sb);
  EXPECT_GT(cv::mean((a - ma[0]).mul(b - mb[0]))[0] / (sa[0] * sb[0]), 0.98);  // same order
  EXPECT_NE(message_of([] { to_bgr8(cv::Mat(), "frame 7"); }).find("frame 7"), std::string::npos);
}

TEST(BadInput, UnreadableFilesNameThePathAndTheReason) {
  test::TempDir d("unreadable");
  const auto missing = (d.path / "nope.png").string();
  EXPECT_NE(message_of([&] { read_image_bgr8(missing); }).find("nope.png: no such file"), std::string::npos);
  const auto corrupt = (d.path / "corrupt.jpg").string();
  std::ofstream(corrupt) << "this is not a JPEG at all";
  const std::string m = message_of([&] { read_image_bgr8(corrupt); });
  EXPECT_NE(m.find("corrupt.jpg"), std::string::npos) << m;
  EXPECT_NE(m.find("cannot decode"), std::string::npos) << m;
  // A truncated real image.
  std::vector<uint8_t> buf;
  cv::imencode(".png", rendered(), buf);
  const auto trunc = (d.path / "trunc.png").string();
  std::ofstream(trunc, std::ios::binary).write(reinterpret_cast<const char*>(buf.data()), long(buf.size() / 3));
  EXPECT_NE(message_of([&] { read_image_bgr8(trunc); }).find("trunc.png"), std::string::npos);
}

TEST(BadInput, GreyRgbaAndSixteenBitFramesStillDetect) {
  auto det = make_detector({});
  const cv::Mat bgr = rendered(15, 0);
  const Detection ref = det->detect(bgr);
  ASSERT_TRUE(ref.has_horizon);
  cv::Mat grey, rgba, deep;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2BGRA);
  bgr.convertTo(deep, CV_16UC3, 257.0);
  for (const cv::Mat& m : {grey, rgba, deep}) {
    const Detection d = det->detect(to_bgr8(m));
    ASSERT_TRUE(d.has_horizon) << d.reason;
    EXPECT_NEAR(d.line.angle_deg(), ref.line.angle_deg(), 0.2);
  }
}

TEST(BadInput, TinyImagesGiveNoHorizonWithAReason) {
  auto det = make_detector({});
  for (cv::Size s : {cv::Size(1, 1), cv::Size(3, 2), cv::Size(7, 100)}) {
    const Detection d = det->detect(cv::Mat(s, CV_8UC3, cv::Scalar(200, 150, 100)));
    EXPECT_FALSE(d.has_horizon);
    EXPECT_NE(d.reason.find("too small"), std::string::npos) << d.reason;
  }
  EXPECT_THROW(det->detect(cv::Mat()), Error);
}

TEST(BadInput, AllSkyAndAllGroundGiveNoConfidentLine) {
  auto det = make_detector({});
  const Detection sky = det->detect(rendered(0, 60));  // looking far above the horizon
  EXPECT_FALSE(sky.has_horizon) << "confidence " << sky.confidence;
  EXPECT_FALSE(sky.reason.empty());
  const Detection ground = det->detect(rendered(0, -60));  // looking down at the fields
  EXPECT_TRUE(!ground.has_horizon || ground.confidence < 0.5) << "confidence " << ground.confidence;
  const Detection flat = det->detect(cv::Mat(300, 480, CV_8UC3, cv::Scalar(128, 128, 128)));
  EXPECT_FALSE(flat.has_horizon);
}

TEST(BadInput, VeryLargeFrame) {
  // 6000 × 3750: segmented at the coarse size, refined on the full frame.
  cv::Mat big;
  cv::resize(rendered(-20, 4), big, {6000, 3750}, 0, 0, cv::INTER_LINEAR);
  auto det = make_detector({});
  const Detection d = det->detect(big);
  ASSERT_TRUE(d.has_horizon) << d.reason;
  EXPECT_NEAR(d.line.angle_deg(), 20.0, 0.3);  // roll −20° ⇒ the line descends to the right
}

TEST(BadInput, InvalidOptionsAreRejectedWithTheReason) {
  PipelineOptions o;
  o.hfov_deg = std::nan("");
  // The library names the quantity, not a CLI flag.
  const std::string hfov = message_of([&] { Pipeline p(o); });
  EXPECT_NE(hfov.find("field of view"), std::string::npos) << hfov;
  EXPECT_EQ(hfov.find("--"), std::string::npos) << hfov;
  o.hfov_deg = -30;
  EXPECT_THROW(Pipeline p(o), Error);
  o = PipelineOptions{};
  CameraModel c = test::test_camera();
  c.fx = -1;
  o.camera = c;
  EXPECT_NE(message_of([&] { Pipeline p(o); }).find("focal"), std::string::npos);
  DetectorOptions d;
  d.method = static_cast<Method>(42);  // an enum value from a cast or a corrupt config
  EXPECT_NE(message_of([&] { make_detector(d); }).find("method"), std::string::npos);
  d = DetectorOptions{};
  d.preset = static_cast<Preset>(42);
  EXPECT_THROW(make_detector(d), Error);
}

TEST(BadInput, CameraFileForAnotherAspectRatioIsAClearErrorPerFrame) {
  PipelineOptions o;
  o.camera = test::test_camera({640, 480});
  Pipeline p(o);
  const std::string m = message_of([&] { p.process(rendered()); });
  EXPECT_NE(m.find("aspect ratio"), std::string::npos) << m;
}

// Every format Horizon reads has its size read from the header, exactly, before any decoder:
// one pixel under the claim is refused, the claim itself decodes. A header claiming far more than
// its bytes hold is refused without decoding, and bytes of another format never reach a decoder.
TEST(BadInput, EveryFormatsSizeIsReadFromItsHeaderBeforeDecoding) {
  test::TempDir d("headers");
  const cv::Mat bgr = rendered(10, 2, {256, 160});
  cv::Mat grey, flt;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  bgr.convertTo(flt, CV_32FC3, 1.0 / 255);
  const int64_t px = int64_t(bgr.total());
  const std::vector<std::pair<std::string, std::string>> files{
      {"png", "PNG"}, {"jpg", "JPEG"}, {"bmp", "BMP"},       {"tif", "TIFF"},    {"webp", "WebP"},
      {"pgm", "PNM"}, {"ppm", "PNM"},  {"jp2", "JPEG 2000"}, {"exr", "OpenEXR"}, {"hdr", "Radiance HDR"}};
  for (const auto& [ext, format] : files) {
    const std::string path = (d.path / ("f." + ext)).string();
    const cv::Mat& m = ext == "exr" || ext == "hdr" ? flt : ext == "pgm" ? grey : bgr;
    ASSERT_TRUE(cv::imwrite(path, m)) << path;
    const ImageHeader h = read_image_header(path);
    ASSERT_NE(h.format, nullptr) << path;
    EXPECT_EQ(std::string(h.format), format) << path;
    EXPECT_EQ(h.pixels, px) << path;
    EXPECT_NE(message_of([&] { read_image_bgr8(path, px - 1); }).find("not decoded"), std::string::npos) << path;
    EXPECT_EQ(read_image_bgr8(path, px).size(), bgr.size()) << path;
  }
  // A BMP and a PNM that claim 40000 × 40000 pixels (4.8 GB decoded) in a few bytes.
  std::vector<uint8_t> bmp;
  cv::imencode(".bmp", bgr, bmp);
  for (int i : {18, 22}) bmp[size_t(i)] = 0x40, bmp[size_t(i) + 1] = 0x9C, bmp[size_t(i) + 2] = bmp[size_t(i) + 3] = 0;
  std::ofstream(d.path / "huge.bmp", std::ios::binary).write(reinterpret_cast<const char*>(bmp.data()), 200);
  std::ofstream(d.path / "huge.pgm", std::ios::binary) << "P5\n# a comment\n40000 40000\n255\n" << std::string(64, 'x');
  for (const char* name : {"huge.bmp", "huge.pgm"}) {
    const std::string m = message_of([&] { read_image_bgr8((d.path / name).string()); });
    EXPECT_NE(m.find("1600000000 pixels is more than --max-pixels"), std::string::npos) << m;
  }
  // A DICOM file named .png (its third-party decoder once aborted on fuzzed bytes), and a known
  // signature whose header names no size.
  std::string dicom(128, '\0');
  dicom += "DICM";
  std::ofstream(d.path / "scan.png", std::ios::binary) << dicom << std::string(64, '\0');
  std::ofstream(d.path / "short.bmp", std::ios::binary) << "BM\x10";
  const std::string a = message_of([&] { read_image_bgr8((d.path / "scan.png").string()); });
  EXPECT_NE(a.find("scan.png: cannot decode (not an image in a format Horizon reads"), std::string::npos) << a;
  const std::string b = message_of([&] { read_image_bgr8((d.path / "short.bmp").string()); });
  EXPECT_NE(b.find("short.bmp: cannot decode (BMP header truncated"), std::string::npos) << b;
}
