#include "image/filters.hpp"

#include "horizon/types.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace horizon {

namespace {

// OpenCV's borderInterpolate for cv::BORDER_REFLECT (fedcba|abcdefgh|hgfedcb), at any distance.
int reflect(int p, int n) {
  if (n == 1) return 0;
  while (p < 0 || p >= n) p = p < 0 ? -p - 1 : 2 * n - 1 - p;
  return p;
}

// cv::getGaussianKernel(round(8σ + 1) | 1, σ, CV_32F): the taps in double, normalised, as float.
void gaussian_kernel(double sigma, std::vector<float>& k) {
  const int n = int(std::lrint(sigma * 8 + 1)) | 1;
  const double scale2 = -0.5 / (sigma * sigma), centre = (n - 1) * 0.5;
  double sum = 0;
  for (int i = 0; i < n; ++i) sum += std::exp(scale2 * (i - centre) * (i - centre));
  k.resize(size_t(n));
  for (int i = 0; i < n; ++i) k[size_t(i)] = float(std::exp(scale2 * (i - centre) * (i - centre)) / sum);
}

// out[j] = Σ_k kernel[k]·tap(k)[j] for a symmetric kernel (kernel[k] = kernel[n − 1 − k]): the
// mirrored taps share one multiply, each a pass over the whole row (it vectorises).
template <class Tap>
void symmetric_taps(const std::vector<float>& kernel, Tap tap, int len, float* out) {
  const int n = int(kernel.size()), r = n / 2;
  const float w0 = kernel[size_t(r)];
  const float* c = tap(r);
  for (int j = 0; j < len; ++j) out[j] = w0 * c[j];
  for (int k = 0; k < r; ++k) {
    const float w = kernel[size_t(k)];
    const float *a = tap(k), *b = tap(n - 1 - k);
    for (int j = 0; j < len; ++j) out[j] += w * (a[j] + b[j]);
  }
}

void expect_f32(const cv::Mat& m, int channels, const char* what) {
  if (m.empty() || m.depth() != CV_32F || (channels > 0 && m.channels() != channels))
    throw Error(std::string(what) + ": expected a non-empty float image" +
                (channels > 0 ? " of " + std::to_string(channels) + " channel(s)" : ""));
}

}  // namespace

void gaussian_blur_f32(cv::Mat& img, double sigma, FilterScratch& s) {
  expect_f32(img, 0, "gaussian_blur_f32");
  if (!(sigma > 0)) throw Error("gaussian_blur_f32: sigma must be > 0");
  gaussian_kernel(sigma, s.kernel);
  const int W = img.cols, H = img.rows, cn = img.channels(), n = int(s.kernel.size()), r = n / 2;
  const int row_len = W * cn;
  s.blur_pass.create(img.size(), img.type());
  s.line.resize(size_t((W + 2 * r) * cn));
  // Along each row: the row with its reflected border, then Σ_k k[k]·line[x + k], channels and
  // pixels alike along the row.
  for (int y = 0; y < H; ++y) {
    const float* in = img.ptr<float>(y);
    for (int i = -r; i < W + r; ++i) std::copy_n(in + reflect(i, W) * cn, cn, &s.line[size_t((i + r) * cn)]);
    symmetric_taps(
        s.kernel, [&](int k) { return &s.line[size_t(k * cn)]; }, row_len, s.blur_pass.ptr<float>(y));
  }
  // Down each column: Σ_k k[k]·pass(reflect(y − r + k)), row by row.
  for (int y = 0; y < H; ++y) {
    symmetric_taps(
        s.kernel, [&](int k) { return s.blur_pass.ptr<float>(reflect(y - r + k, H)); }, row_len, img.ptr<float>(y));
  }
}

void min_filter_f32(const cv::Mat& src, int patch, cv::Mat& dst, FilterScratch& s) {
  expect_f32(src, 1, "min_filter_f32");
  if (patch < 1 || patch % 2 == 0) throw Error("min_filter_f32: the patch must be odd and >= 1");
  const int W = src.cols, H = src.rows, r = patch / 2;
  s.min_pass.create(src.size(), CV_32FC1);
  for (int y = 0; y < H; ++y) {
    const float* in = src.ptr<float>(y);
    float* out = s.min_pass.ptr<float>(y);
    for (int x = 0; x < W; ++x) out[x] = *std::min_element(in + std::max(0, x - r), in + std::min(W, x + r + 1));
  }
  dst.create(src.size(), CV_32FC1);  // after the first pass: dst may be src
  for (int y = 0; y < H; ++y) {
    float* out = dst.ptr<float>(y);
    const int y1 = std::min(H, y + r + 1);
    std::copy_n(s.min_pass.ptr<float>(std::max(0, y - r)), W, out);
    for (int yy = std::max(0, y - r) + 1; yy < y1; ++yy) {
      const float* p = s.min_pass.ptr<float>(yy);
      for (int x = 0; x < W; ++x) out[x] = std::min(out[x], p[x]);
    }
  }
}

namespace {

// One axis of INTER_LINEAR: per output sample the first input sample and the weight of the next.
void linear_taps(int n_in, int n_out, std::vector<int>& first, std::vector<float>& alpha) {
  const double scale = double(n_in) / n_out;
  first.resize(size_t(n_out));
  alpha.resize(size_t(n_out));
  for (int o = 0; o < n_out; ++o) {
    float f = float((o + 0.5) * scale - 0.5);
    int i = int(std::floor(f));
    f -= float(i);
    if (i < 0) f = 0, i = 0;
    if (i >= n_in - 1) f = 0, i = n_in - 1;
    first[size_t(o)] = i;
    alpha[size_t(o)] = f;
  }
}

// Input row `y` resampled along x into `out` (x_offset is in floats, channels included). CN is
// the channel count as a compile-time constant for one and three channels (0: run time).
template <int CN>
void resample_row(const cv::Mat& src, int y, const FilterScratch& s, int cn_run, std::vector<float>& out) {
  const int cn = CN ? CN : cn_run;
  const float* in = src.ptr<float>(y);
  const int last = (src.cols - 1) * cn;
  float* o = out.data();
  for (size_t i = 0; i < s.x_offset.size(); ++i, o += cn) {
    const int a = s.x_offset[i], b = std::min(a + cn, last);
    const float w = s.x_alpha[i];
    for (int c = 0; c < cn; ++c) o[c] = in[a + c] * (1 - w) + in[b + c] * w;
  }
}

void resample_row_any(const cv::Mat& src, int y, const FilterScratch& s, int cn, std::vector<float>& out) {
  if (cn == 1)
    resample_row<1>(src, y, s, cn, out);
  else if (cn == 3)
    resample_row<3>(src, y, s, cn, out);
  else
    resample_row<0>(src, y, s, cn, out);
}

}  // namespace

void resize_linear_f32(const cv::Mat& src, cv::Size size, cv::Mat& dst, FilterScratch& s) {
  expect_f32(src, 0, "resize_linear_f32");
  if (size.width < 1 || size.height < 1) throw Error("resize_linear_f32: the output size must be positive");
  if (dst.data == src.data) throw Error("resize_linear_f32: the output must not be the input");
  const int cn = src.channels(), row_len = size.width * cn;
  linear_taps(src.cols, size.width, s.x_offset, s.x_alpha);
  for (int& o : s.x_offset) o *= cn;
  linear_taps(src.rows, size.height, s.y_row, s.y_alpha);
  s.upper.resize(size_t(row_len));
  s.lower.resize(size_t(row_len));
  dst.create(size, src.type());
  int upper_row = -1, lower_row = -1;  // the input rows now held in s.upper and s.lower
  for (int y = 0; y < size.height; ++y) {
    const int a = s.y_row[size_t(y)], b = std::min(a + 1, src.rows - 1);
    if (a == lower_row) {  // one row down: the lower row becomes the upper
      std::swap(s.upper, s.lower);
      std::swap(upper_row, lower_row);
    }
    if (a != upper_row) {
      resample_row_any(src, a, s, cn, s.upper);
      upper_row = a;
    }
    if (b != lower_row) {
      resample_row_any(src, b, s, cn, s.lower);
      lower_row = b;
    }
    const float w = s.y_alpha[size_t(y)];
    float* out = dst.ptr<float>(y);
    for (int j = 0; j < row_len; ++j) out[j] = s.upper[size_t(j)] * (1 - w) + s.lower[size_t(j)] * w;
  }
}

void add_histogram_u8(const uint8_t* p, int n, int stride, int hist[256]) {
  // Four partial histograms: a run of one grey level (a smooth sky) would otherwise make each
  // increment wait for the one before.
  int part[4][256] = {};
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    ++part[0][p[size_t(i) * stride]];
    ++part[1][p[size_t(i + 1) * stride]];
    ++part[2][p[size_t(i + 2) * stride]];
    ++part[3][p[size_t(i + 3) * stride]];
  }
  for (; i < n; ++i) ++part[0][p[size_t(i) * stride]];
  for (int v = 0; v < 256; ++v) hist[v] += part[0][v] + part[1][v] + part[2][v] + part[3][v];
}

void equalize_hist_u8(cv::Mat& img) {
  if (img.empty() || img.type() != CV_8UC1) throw Error("equalize_hist_u8: expected a non-empty 8-bit grey image");
  int hist[256] = {0};
  for (int y = 0; y < img.rows; ++y) add_histogram_u8(img.ptr<uint8_t>(y), img.cols, 1, hist);
  int i = 0;
  while (!hist[i]) ++i;
  const int total = int(img.total());
  uint8_t lut[256] = {0};
  if (hist[i] == total) {  // one grey level: OpenCV sets the image to it
    std::fill_n(lut, 256, uint8_t(i));
  } else {
    const float scale = 255.f / float(total - hist[i]);
    int sum = 0;
    for (lut[i++] = 0; i < 256; ++i) {
      sum += hist[i];
      lut[i] = cv::saturate_cast<uint8_t>(float(sum) * scale);
    }
  }
  for (int y = 0; y < img.rows; ++y) {
    uint8_t* r = img.ptr<uint8_t>(y);
    for (int x = 0; x < img.cols; ++x) r[x] = lut[r[x]];
  }
}

}  // namespace horizon
