// The image kernels shared by the stages (src/image/processing, src/image/filters): Otsu, the
// area downscale, the median filter and the dehazing front end's float filters, each against
// OpenCV's own.
#include "horizon/sim.hpp"
#include "image/filters.hpp"
#include "image/processing.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using namespace horizon;

TEST(Processing, OtsuThresholdIsOpenCvs) {
  // Sky growing uses our own Otsu (no thresholded image written); it must pick OpenCV's level,
  // ties and empty classes included.
  cv::RNG rng(3);
  for (int trial = 0; trial < 30; ++trial) {
    cv::Mat g(37 + trial, 51, CV_8U);
    if (trial % 3 == 0)
      rng.fill(g, cv::RNG::UNIFORM, 0, 256);
    else if (trial % 3 == 1)
      rng.fill(g, cv::RNG::NORMAL, 60 + 4 * trial, 10 + trial);
    else
      g.setTo(trial * 7 % 256);  // one grey level: no split
    if (trial % 5 == 4) g(cv::Rect(0, 0, 20, 10)).setTo(250);
    cv::Mat dummy;
    EXPECT_EQ(horizon::otsu_threshold(g), cv::threshold(g, dummy, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU))
        << "trial " << trial;
  }
}

TEST(Processing, IntegerRatioDownscaleIsTheRoundedBoxMean) {
  // Integer ratios: every output is (box sum + area/2) / area exactly — the multiply-and-shift
  // that replaces the division must not be off by one anywhere, so every box sum a box can take
  // is produced, from the smallest to 255·area, plus the exact multiples of the area where a
  // quotient that is slightly low would be truncated. Boxes: the widths with their own unrolled
  // code (2, 3 = 480×300 → 160×100, 4, 6, 8, 12 = 1920×1200 → 160×100), one without (5×7), and
  // one too tall for 16-bit column sums (1×258).
  horizon::DownscaleScratch scratch;
  for (const cv::Size k : {cv::Size(2, 2), cv::Size(3, 3), cv::Size(4, 4), cv::Size(6, 6), cv::Size(8, 8),
                           cv::Size(12, 12), cv::Size(5, 7), cv::Size(1, 258)}) {
    const int area = k.area(), n_sums = 255 * area + 1;
    const int out_w = 256, out_h = (n_sums + out_w - 1) / out_w;
    cv::Mat in(out_h * k.height, out_w * k.width, CV_8U, cv::Scalar(0));
    for (int i = 0; i < out_w * out_h; ++i) {  // box i holds sum min(i, 255·area)
      int left = std::min(i, n_sums - 1);
      const int bx = i % out_w, by = i / out_w;
      for (int dy = 0; dy < k.height; ++dy)
        for (int dx = 0; dx < k.width; ++dx) {
          const int v = std::min(left, 255);
          in.at<uint8_t>(by * k.height + dy, bx * k.width + dx) = uint8_t(v);
          left -= v;
        }
    }
    cv::Mat out;
    horizon::downscale_area_u8(in, {out_w, out_h}, out, scratch);
    int wrong = 0;
    for (int i = 0; i < out_w * out_h; ++i) {
      const int sum = std::min(i, n_sums - 1);
      wrong += out.at<uint8_t>(i / out_w, i % out_w) != (sum + area / 2) / area;
    }
    EXPECT_EQ(wrong, 0) << k;
  }
}

TEST(Processing, MedianBlurIsOpenCvs) {
  // Exactly cv::medianBlur (borders replicated) for every window the HSV segmentation can use and
  // more, on noise (every rank distribution), on a smooth ramp with a step (long runs of equal
  // levels, where the tracked median must skip empty and full bins), on sizes smaller than the
  // window and on a rendered frame.
  cv::RNG rng(5);
  std::vector<uint8_t> padded;
  cv::Mat ramp(61, 97, CV_8U);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x) ramp.at<uint8_t>(y, x) = uint8_t(x < 50 ? 2 * x + y / 8 : 250 - y);
  std::vector<cv::Mat> images = {ramp};
  for (const cv::Size s : {cv::Size(1, 1), cv::Size(3, 2), cv::Size(5, 40), cv::Size(240, 150), cv::Size(33, 17)}) {
    cv::Mat noise(s, CV_8U);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    images.push_back(noise);
  }
  cv::Mat sparse(50, 70, CV_8U, cv::Scalar(0));  // mostly 0 with a few 255: the extremes
  for (int i = 0; i < 200; ++i) sparse.at<uint8_t>(rng.uniform(0, 50), rng.uniform(0, 70)) = 255;
  images.push_back(sparse);
  cv::Mat rendered;
  cv::cvtColor(horizon::render_forward(horizon::CameraModel::from_hfov({240, 150}, 73.3), {12, 3}, 40, {0, 0},
                                       horizon::SceneParams{})
                   .bgr,
               rendered, cv::COLOR_BGR2GRAY);
  images.push_back(rendered);
  for (const cv::Mat& im : images)
    for (const int k : {1, 3, 5, 7, 9, 15, 21, 31}) {
      cv::Mat ours, theirs;
      horizon::median_blur_u8(im, k, ours, padded);
      cv::medianBlur(im, theirs, k);
      EXPECT_EQ(cv::countNonZero(ours != theirs), 0) << im.size() << " window " << k;
    }
}

TEST(Processing, AreaDownscaleAgreesWithOpenCvInterArea) {
  // Our allocation-free area averaging against cv::resize(INTER_AREA): integer ratios (box sums)
  // and fractional ones (area weights), on noise and on a smooth ramp. ±1 grey level (rounding).
  cv::RNG rng(11);
  horizon::DownscaleScratch scratch;
  const cv::Size cases[][2] = {{{480, 300}, {160, 100}}, {{240, 150}, {160, 100}}, {{1920, 1200}, {160, 100}},
                               {{333, 207}, {160, 99}},  {{97, 61}, {41, 23}},     {{480, 480}, {160, 160}}};
  for (auto& c : cases) {
    cv::Mat noise(c[0], CV_8U), ramp(c[0], CV_8U);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    for (int y = 0; y < ramp.rows; ++y)
      for (int x = 0; x < ramp.cols; ++x) ramp.at<uint8_t>(y, x) = uint8_t((x * 255) / ramp.cols ^ (y & 16));
    for (const cv::Mat* in : {&noise, &ramp}) {
      cv::Mat ours, ref;
      horizon::downscale_area_u8(*in, c[1], ours, scratch);
      cv::resize(*in, ref, c[1], 0, 0, cv::INTER_AREA);
      double max_diff = 0;
      cv::minMaxLoc(cv::abs(cv::Mat_<int>(ours) - cv::Mat_<int>(ref)), nullptr, &max_diff);
      EXPECT_LE(max_diff, 1.0) << c[0] << " -> " << c[1];
      EXPECT_NEAR(cv::mean(ours)[0], cv::mean(ref)[0], 0.5) << c[0] << " -> " << c[1];
    }
  }
}

namespace {
// The largest absolute difference between two images of the same size and type.
double max_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a.type(), b.type());
  if (a.size() != b.size() || a.type() != b.type()) return 1e9;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  double d = 0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &d);
  return d;
}

// Float test images in [0, 1]: noise, and a ramp with a step, of the given size and channels.
std::vector<cv::Mat> float_images(cv::Size s, int cn, cv::RNG& rng) {
  cv::Mat noise(s, CV_32FC(cn)), ramp(s, CV_32FC(cn));
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width * cn; ++x)
      ramp.ptr<float>(y)[x] = float(x < s.width * cn / 2 ? 0.2 + 0.001 * (x + y) : 0.9 - 0.002 * y);
  return {noise, ramp};
}

const cv::Size kFloatSizes[] = {{60, 37}, {120, 75}, {7, 5}, {1, 9}, {13, 1}, {2, 2}};
}  // namespace

TEST(Filters, GaussianBlurIsOpenCvs) {
  // The dehazing front end's illumination blur, against cv::GaussianBlur with a reflected border:
  // sizes smaller than the kernel (the border reflected more than once) and single rows and
  // columns included, for the σ the working resolution gives (0.5 px and up).
  cv::RNG rng(21);
  horizon::FilterScratch scratch;
  for (const cv::Size s : kFloatSizes)
    for (const int cn : {1, 3})
      for (const cv::Mat& im : float_images(s, cn, rng))
        for (const double sigma : {0.5, 1.8, 3.6, 7.2}) {
          cv::Mat ours = im.clone(), theirs;
          horizon::gaussian_blur_f32(ours, sigma, scratch);
          cv::GaussianBlur(im, theirs, cv::Size(), sigma, sigma, cv::BORDER_REFLECT);
          EXPECT_LE(max_abs_diff(ours, theirs), 1e-5) << s << " cn " << cn << " sigma " << sigma;
        }
}

TEST(Filters, MinFilterIsOpenCvsErosion) {
  // The dark channel's patch minimum, against cv::erode with a rectangle: exact, windows wider
  // than the image included, in place too.
  cv::RNG rng(22);
  horizon::FilterScratch scratch;
  for (const cv::Size s : kFloatSizes)
    for (const cv::Mat& im : float_images(s, 1, rng))
      for (const int patch : {1, 3, 5, 9, 15}) {
        cv::Mat ours, theirs, in_place = im.clone();
        horizon::min_filter_f32(im, patch, ours, scratch);
        horizon::min_filter_f32(in_place, patch, in_place, scratch);
        cv::erode(im, theirs, cv::getStructuringElement(cv::MORPH_RECT, {patch, patch}));
        EXPECT_EQ(max_abs_diff(ours, theirs), 0.0) << s << " patch " << patch;
        EXPECT_EQ(max_abs_diff(in_place, theirs), 0.0) << s << " patch " << patch << " in place";
      }
  cv::Mat out;
  EXPECT_THROW(horizon::min_filter_f32(cv::Mat(5, 5, CV_32F, cv::Scalar(0)), 4, out, scratch), horizon::Error);
}

TEST(Filters, LinearResizeIsOpenCvs) {
  // The upsampling of the illumination gain to the input frame, against cv::resize(INTER_LINEAR):
  // integer and fractional factors, one and three channels, and a downscale.
  cv::RNG rng(23);
  horizon::FilterScratch scratch;
  for (const cv::Size s : kFloatSizes)
    for (const int cn : {1, 3})
      for (const cv::Mat& im : float_images(s, cn, rng))
        for (const cv::Size out_size : {cv::Size(s.width * 4, s.height * 4), cv::Size(240, 150), cv::Size(5, 3)}) {
          cv::Mat ours, theirs;
          horizon::resize_linear_f32(im, out_size, ours, scratch);
          cv::resize(im, theirs, out_size, 0, 0, cv::INTER_LINEAR);
          EXPECT_LE(max_abs_diff(ours, theirs), 1e-5) << s << " -> " << out_size << " cn " << cn;
        }
}

TEST(Filters, EqualizeHistIsOpenCvs) {
  // Exactly cv::equalizeHist: noise, a narrow histogram, a single level, and a rendered frame.
  cv::RNG rng(24);
  cv::Mat noise(37, 51, CV_8U), narrow(40, 60, CV_8U), flat(9, 9, CV_8U, cv::Scalar(77)), rendered;
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  rng.fill(narrow, cv::RNG::NORMAL, 128, 3);
  cv::cvtColor(horizon::render_forward(horizon::CameraModel::from_hfov({240, 150}, 73.3), {12, 3}, 40, {0, 0},
                                       horizon::SceneParams{})
                   .bgr,
               rendered, cv::COLOR_BGR2GRAY);
  for (const cv::Mat& im : {noise, narrow, flat, rendered}) {
    cv::Mat ours = im.clone(), theirs;
    horizon::equalize_hist_u8(ours);
    cv::equalizeHist(im, theirs);
    EXPECT_EQ(cv::countNonZero(ours != theirs), 0) << im.size();
  }
}

TEST(Filters, HistogramCountsEveryStrideThValue) {
  // Against a plain count, for lengths that are and are not multiples of the four partial
  // histograms, strides 1 and 2, and a run of one level; the counts are added to what is there.
  cv::RNG rng(26);
  cv::Mat row(1, 103, CV_8U);
  rng.fill(row, cv::RNG::UNIFORM, 0, 256);
  row.colRange(10, 60).setTo(200);
  const uint8_t* p = row.ptr<uint8_t>();
  for (const int stride : {1, 2})
    for (const int n : {0, 1, 4, 7, 51}) {
      int ours[256], plain[256];
      std::fill_n(ours, 256, 3);
      std::fill_n(plain, 256, 3);
      horizon::add_histogram_u8(p, n, stride, ours);
      for (int i = 0; i < n; ++i) ++plain[p[i * stride]];
      EXPECT_TRUE(std::equal(ours, ours + 256, plain)) << "n " << n << " stride " << stride;
    }
}

TEST(Filters, FloatAreaDownscaleIsOpenCvsInterArea) {
  // The dehazing front end's first step: a colour frame averaged to the working resolution in
  // whole grey levels, as float times the scale, against cv::resize(INTER_AREA) of the 8-bit
  // frame converted the same way: ±1 level where OpenCV's fixed point rounds a half the other way.
  cv::RNG rng(25);
  horizon::DownscaleScratch scratch;
  for (const cv::Size in_size : {cv::Size(240, 150), cv::Size(97, 61), cv::Size(480, 300)})
    for (const cv::Size out_size : {cv::Size(in_size.width / 4, in_size.height / 4), cv::Size(41, 23), in_size}) {
      cv::Mat bgr(in_size, CV_8UC3), resized, theirs, ours;
      rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
      cv::resize(bgr, resized, out_size, 0, 0, cv::INTER_AREA);
      resized.convertTo(theirs, CV_32FC3, 1.0 / 255);
      horizon::downscale_area_f32(bgr, out_size, 1.0f / 255, ours, scratch);
      EXPECT_LE(max_abs_diff(ours, theirs), 1.0 / 255 + 1e-6) << in_size << " -> " << out_size;
      EXPECT_NEAR(cv::mean(ours)[0], cv::mean(theirs)[0], 0.05 / 255) << in_size << " -> " << out_size;
    }
}
