#include "image/processing.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

namespace horizon {

std::string too_small_reason(cv::Size s) {
  if (s.width >= kMinDetectSide && s.height >= kMinDetectSide) return "";
  return "image too small (" + std::to_string(s.width) + "x" + std::to_string(s.height) + " px; at least " +
         std::to_string(kMinDetectSide) + "x" + std::to_string(kMinDetectSide) + " expected)";
}

namespace {
// The output size of to_processing_size (the input's own when it is small enough).
cv::Size processing_size(cv::Size input, int max_side) {
  const int longer = std::max(input.width, input.height);
  if (max_side <= 0 || longer <= max_side) return input;
  const double f = double(max_side) / longer;
  return {std::max(kMinDetectSide, int(std::lround(input.width * f))),
          std::max(kMinDetectSide, int(std::lround(input.height * f)))};
}
}  // namespace

namespace {

// One output row per ky input rows: column sums of type Sum, then groups of kx columns, each
// box sum divided by `area` as (sum + area/2)·m >> 40. KX is the box width as a compile-time
// constant for the common ratios (the inner loop unrolls), 0 = the run-time kx.
template <typename Sum, int KX>
void box_rows(const cv::Mat& in, int kx, int ky, uint32_t area, uint64_t m, Sum* col, cv::Mat& out) {
  const int kxs = KX ? KX : kx;
  const int Wi = in.cols;
  for (int yo = 0; yo < out.rows; ++yo) {
    const uint8_t* r0 = in.ptr<uint8_t>(yo * ky);
    for (int i = 0; i < Wi; ++i) col[i] = r0[i];
    for (int j = 1; j < ky; ++j) {
      const uint8_t* r = in.ptr<uint8_t>(yo * ky + j);
      for (int i = 0; i < Wi; ++i) col[i] = Sum(col[i] + r[i]);
    }
    uint8_t* o = out.ptr<uint8_t>(yo);
    for (int xo = 0; xo < out.cols; ++xo) {
      uint32_t sum = 0;
      for (int i = 0; i < kxs; ++i) sum += col[xo * kxs + i];
      o[xo] = uint8_t((uint64_t(sum + area / 2) * m) >> 40);
    }
  }
}

template <typename Sum>
void box_rows_of_width(const cv::Mat& in, int kx, int ky, uint32_t area, uint64_t m, Sum* col, cv::Mat& out) {
  switch (kx) {  // the ratios from the usual widths (320 to 1920 px) to 160 px
    case 2: box_rows<Sum, 2>(in, kx, ky, area, m, col, out); break;
    case 3: box_rows<Sum, 3>(in, kx, ky, area, m, col, out); break;
    case 4: box_rows<Sum, 4>(in, kx, ky, area, m, col, out); break;
    case 6: box_rows<Sum, 6>(in, kx, ky, area, m, col, out); break;
    case 8: box_rows<Sum, 8>(in, kx, ky, area, m, col, out); break;
    case 12: box_rows<Sum, 12>(in, kx, ky, area, m, col, out); break;
    default: box_rows<Sum, 0>(in, kx, ky, area, m, col, out); break;
  }
}

// Integer ratios: exact box sums (rows first, then groups of kx columns), rounded half up.
// (sum + area/2) / area by a multiply and a shift: with m = ⌊2^40/area⌋ + 1 the product
// overestimates the quotient by less than sum/2^40 < 256·area/2^40, which is below the distance
// 1/area to the next integer whenever area < 2^16: the floor is exact, without a division per
// output pixel. Column sums in 16 bits while ky rows of 255 fit (ky ≤ 257): eight lanes per SSE2
// add instead of four; taller boxes fall back to 32 bits. Same sums either way.
void downscale_integer_ratio(const cv::Mat& in, cv::Mat& out, DownscaleScratch& sc) {
  const int kx = in.cols / out.cols, ky = in.rows / out.rows;
  const uint32_t area = uint32_t(kx * ky);
  if (area >= (1u << 16)) throw Error("downscale: a box of " + std::to_string(area) + " pixels (at most 65535)");
  const uint64_t m = (uint64_t(1) << 40) / area + 1;
  if (ky <= 257) {
    sc.column_sum16.resize(size_t(in.cols));
    box_rows_of_width(in, kx, ky, area, m, sc.column_sum16.data(), out);
  } else {
    sc.column_sum.resize(size_t(in.cols));
    box_rows_of_width(in, kx, ky, area, m, sc.column_sum.data(), out);
  }
}

// Fractional ratios: output pixel i covers input [i·s, (i+1)·s) on each axis and each input
// pixel counts by its overlap with that interval (the pixel-area relation), normalised by s.
// Along x the weights are computed once per frame into the scratch (x_first, x_count, x_weight).
void area_weights_x(int Wi, int Wo, DownscaleScratch& sc) {
  const double sx = double(Wi) / Wo;
  sc.x_first.resize(size_t(Wo));
  sc.x_count.resize(size_t(Wo));
  sc.x_weight.clear();
  for (int xo = 0; xo < Wo; ++xo) {
    const double x0 = xo * sx, x1 = std::min(double(Wi), (xo + 1) * sx);
    sc.x_first[size_t(xo)] = int(x0);
    int n = 0;
    for (int i = int(x0); i < Wi && i < x1; ++i, ++n)
      sc.x_weight.push_back(float((std::min(double(i + 1), x1) - std::max(double(i), x0)) / sx));
    sc.x_count[size_t(xo)] = n;
  }
}

// The area-weighted sum of the input rows under output row yo, into acc (cols × channels).
void area_row_sum(const cv::Mat& in, int yo, int Ho, float* acc) {
  const int n = in.cols * in.channels(), Hi = in.rows;
  const double sy = double(Hi) / Ho, y0 = yo * sy, y1 = std::min(double(Hi), (yo + 1) * sy);
  std::fill(acc, acc + n, 0.f);
  for (int j = int(y0); j < Hi && j < y1; ++j) {
    const float wy = float((std::min(double(j + 1), y1) - std::max(double(j), y0)) / sy);
    const uint8_t* r = in.ptr<uint8_t>(j);
    for (int i = 0; i < n; ++i) acc[i] += wy * r[i];
  }
}

// Output pixel xo's channel c: its x weights over the row sums.
inline float area_column(const float* acc, const float* w, int first, int count, int cn, int c) {
  const float* a = acc + first * cn + c;
  float v = 0;
  for (int k = 0; k < count; ++k) v += w[k] * a[k * cn];
  return v;
}

void downscale_fractional(const cv::Mat& in, cv::Mat& out, DownscaleScratch& sc) {
  area_weights_x(in.cols, out.cols, sc);
  sc.column_acc.resize(size_t(in.cols));
  for (int yo = 0; yo < out.rows; ++yo) {
    area_row_sum(in, yo, out.rows, sc.column_acc.data());
    uint8_t* o = out.ptr<uint8_t>(yo);
    const float* w = sc.x_weight.data();
    for (int xo = 0; xo < out.cols; ++xo) {
      const int count = sc.x_count[size_t(xo)];
      o[xo] = cv::saturate_cast<uint8_t>(area_column(sc.column_acc.data(), w, sc.x_first[size_t(xo)], count, 1, 0));
      w += count;
    }
  }
}

}  // namespace

void downscale_area_u8(const cv::Mat& in, cv::Size size, cv::Mat& out, DownscaleScratch& sc) {
  if (in.type() != CV_8UC1 || size.width < 1 || size.height < 1 || size.width > in.cols || size.height > in.rows)
    throw Error("downscale: expected an 8-bit grey image and an output size within it");
  out.create(size, CV_8UC1);
  if (in.cols % size.width == 0 && in.rows % size.height == 0)
    downscale_integer_ratio(in, out, sc);
  else
    downscale_fractional(in, out, sc);
}

void downscale_area_f32(const cv::Mat& in, cv::Size size, float scale, cv::Mat& out, DownscaleScratch& sc) {
  const int cn = in.channels();
  if (in.depth() != CV_8U || size.width < 1 || size.height < 1 || size.width > in.cols || size.height > in.rows)
    throw Error("downscale: expected an 8-bit image and an output size within it");
  out.create(size, CV_MAKETYPE(CV_32F, cn));
  area_weights_x(in.cols, size.width, sc);
  sc.column_acc.resize(size_t(in.cols * cn));
  for (int yo = 0; yo < size.height; ++yo) {
    area_row_sum(in, yo, size.height, sc.column_acc.data());
    float* o = out.ptr<float>(yo);
    const float* w = sc.x_weight.data();
    for (int xo = 0; xo < size.width; ++xo) {
      const int count = sc.x_count[size_t(xo)];
      for (int c = 0; c < cn; ++c)
        o[xo * cn + c] =
            scale * float(cvRound(area_column(sc.column_acc.data(), w, sc.x_first[size_t(xo)], count, cn, c)));
      w += count;
    }
  }
}

const cv::Mat& to_processing_size(const cv::Mat& input, int max_side, cv::Mat& out, DownscaleScratch& scratch) {
  const cv::Size ps = processing_size(input.size(), max_side);
  if (ps == input.size()) return input;
  if (input.type() == CV_8UC1)
    downscale_area_u8(input, ps, out, scratch);
  else
    cv::resize(input, out, ps, 0, 0, cv::INTER_AREA);
  return out;
}

const cv::Mat& to_processing_size(const cv::Mat& input, int max_side, cv::Mat& out) {
  DownscaleScratch scratch;
  return to_processing_size(input, max_side, out, scratch);
}

void median_blur_u8(const cv::Mat& src, int ksize, cv::Mat& dst, std::vector<uint8_t>& padded) {
  if (src.type() != CV_8UC1 || ksize < 1 || ksize % 2 == 0)
    throw Error("median filter: expected an 8-bit grey image and an odd window size");
  const int W = src.cols, H = src.rows, r = ksize / 2;
  dst.create(H, W, CV_8U);
  if (W == 0 || H == 0) return;
  // The image with r replicated columns on each side and r replicated rows above and below, so
  // that every window is a plain rectangle of the padded copy.
  const int PW = W + 2 * r, PH = H + 2 * r;
  padded.resize(size_t(PW) * size_t(PH));
  for (int py = 0; py < PH; ++py) {
    const uint8_t* s = src.ptr<uint8_t>(std::clamp(py - r, 0, H - 1));
    uint8_t* d = padded.data() + size_t(py) * size_t(PW);
    std::memset(d, s[0], size_t(r));
    std::memcpy(d + r, s, size_t(W));
    std::memset(d + r + W, s[W - 1], size_t(r));
  }
  // The median is the element of rank n/2 (0-based) of the n = ksize² window values: the level
  // m with below(m) ≤ n/2 < below(m) + hist[m], where below(m) counts the values under m.
  const int half = ksize * ksize / 2;
  // The histogram is kept as four partial counts whose sum is the window's: leaving values
  // are subtracted from parts 0 and 1, entering ones added to parts 2 and 3, alternating by row.
  // In flat regions every update of a column hits the same level, and with one array each
  // update would wait for the previous one's store; with four, four chains run side by side.
  for (int y = 0; y < H; ++y) {
    int32_t part[4][256] = {};
    const uint8_t* top = padded.data() + size_t(y) * size_t(PW);  // the window's first row
    for (int dy = 0; dy < ksize; ++dy)
      for (int dx = 0; dx < ksize; ++dx) ++part[0][top[size_t(dy) * size_t(PW) + size_t(dx)]];
    auto count = [&](int v) { return part[0][v] + part[1][v] + part[2][v] + part[3][v]; };
    int m = 0, below = 0;
    while (below + count(m) <= half) below += count(m++);
    uint8_t* out = dst.ptr<uint8_t>(y);
    out[0] = uint8_t(m);
    for (int x = 1; x < W; ++x) {
      // Column x − 1 of the padded copy leaves the window, column x − 1 + ksize enters.
      const uint8_t* leave = top + (x - 1);
      const uint8_t* enter = top + (x - 1 + ksize);
      int dy = 0;
      for (; dy + 1 < ksize; dy += 2) {
        const size_t o0 = size_t(dy) * size_t(PW), o1 = o0 + size_t(PW);
        const int a0 = leave[o0], a1 = leave[o1], b0 = enter[o0], b1 = enter[o1];
        --part[0][a0];
        --part[1][a1];
        ++part[2][b0];
        ++part[3][b1];
        below += int(b0 < m) + int(b1 < m) - int(a0 < m) - int(a1 < m);
      }
      for (; dy < ksize; ++dy) {
        const size_t o = size_t(dy) * size_t(PW);
        const int a = leave[o], b = enter[o];
        --part[0][a];
        ++part[2][b];
        below += int(b < m) - int(a < m);
      }
      while (below > half) below -= count(--m);
      while (below + count(m) <= half) below += count(m++);
      out[x] = uint8_t(m);
    }
  }
}

void fill_u8(cv::Mat& m, uint8_t value) {
  if (m.depth() != CV_8U) throw Error("fill_u8: expected an 8-bit matrix");
  const size_t row_bytes = size_t(m.cols) * m.elemSize();
  for (int y = 0; y < m.rows; ++y) std::memset(m.ptr(y), value, row_bytes);
}

double otsu_threshold(const cv::Mat& gray8) {
  if (gray8.type() != CV_8UC1) throw Error("Otsu threshold: expected an 8-bit grey image");
  uint32_t h[256] = {};
  for (int y = 0; y < gray8.rows; ++y) {
    const uint8_t* r = gray8.ptr<uint8_t>(y);
    for (int x = 0; x < gray8.cols; ++x) ++h[r[x]];
  }
  const double total = double(gray8.total());
  if (total == 0) return 0;
  // The same recursion and tie rules as OpenCV's getThreshVal_Otsu_8u (first maximum wins).
  const double scale = 1.0 / total;
  double mu = 0;
  for (int i = 0; i < 256; ++i) mu += i * double(h[i]);
  mu *= scale;
  double mu1 = 0, q1 = 0, max_sigma = 0, max_val = 0;
  for (int i = 0; i < 256; ++i) {
    const double p_i = h[i] * scale;
    mu1 *= q1;
    q1 += p_i;
    const double q2 = 1.0 - q1;
    if (std::min(q1, q2) < FLT_EPSILON || std::max(q1, q2) > 1.0 - FLT_EPSILON) continue;
    mu1 = (mu1 + i * p_i) / q1;
    const double mu2 = (mu - q1 * mu1) / q2;
    const double sigma = q1 * q2 * (mu1 - mu2) * (mu1 - mu2);
    if (sigma > max_sigma) {
      max_sigma = sigma;
      max_val = i;
    }
  }
  return max_val;
}

}  // namespace horizon
