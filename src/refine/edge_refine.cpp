#include "refine/edge_refine.hpp"

#include "geometry/line_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#ifdef __SSE2__
#include <emmintrin.h>  // part of every x86-64
#endif

namespace horizon::refine {

void EdgeRefineParams::validate() const {
  auto fail = [](const std::string& m) { throw Error("edge refinement parameters: " + m); };
  if (!(radius_fraction > 0 && radius_fraction < 0.5)) fail("radius_fraction must be in (0, 0.5)");
  if (!(departure > 0 && departure < 1)) fail("departure must be in (0, 1)");
  if (!(std::fabs(footprint_offset_px) <= 2)) fail("footprint_offset_px must be in [-2, 2]");
  if (!(min_contrast >= 0)) fail("min_contrast must be >= 0");
  if (!(band_fraction > 0) || !(min_band_fraction > 0)) fail("bands must be > 0");
  if (iterations < 1) fail("iterations must be >= 1");
  if (max_points < 2) fail("max_points must be >= 2");
  if (!(width_tolerance > 0)) fail("width_tolerance must be > 0");
}

namespace {
// Between columns x0, x1 of rows r0, r1 at fractions (fx, fy).
inline float bilinear(const uint8_t* r0, const uint8_t* r1, int x0, int x1, double fx, double fy) {
  return float((r0[x0] * (1 - fx) + r0[x1] * fx) * (1 - fy) + (r1[x0] * (1 - fx) + r1[x1] * fx) * fy);
}
inline float sample(const cv::Mat& g, double x, double y) {  // bilinear, clamped
  x = std::clamp(x, 0.0, double(g.cols - 1));
  y = std::clamp(y, 0.0, double(g.rows - 1));
  const int x0 = std::min(int(x), g.cols - 2 < 0 ? 0 : g.cols - 2),
            y0 = std::min(int(y), g.rows - 2 < 0 ? 0 : g.rows - 2);
  const int x1 = std::min(x0 + 1, g.cols - 1), y1 = std::min(y0 + 1, g.rows - 1);
  return bilinear(g.ptr<uint8_t>(y0), g.ptr<uint8_t>(y1), x0, x1, x - x0, y - y0);
}
// prof[k] = bilinear sample at q + (R − k·2R/n_steps)·n, k = 0 … n_steps, every sample and its
// 2×2 neighbourhood inside g. The arithmetic is bilinear()'s in double, per SSE2 lane where
// there is SSE2 (every x86-64), the same scalar loop elsewhere: identical values either way.
void sample_profile_inside(const cv::Mat& g, cv::Point2d q, cv::Point2d n, double R, int n_steps, float* prof) {
  const double step = 2 * R / n_steps;
  int k = 0;
#ifdef __SSE2__
  const __m128d vR = _mm_set1_pd(R), vstep = _mm_set1_pd(step), one = _mm_set1_pd(1.0);
  const __m128d qx = _mm_set1_pd(q.x), qy = _mm_set1_pd(q.y), nx = _mm_set1_pd(n.x), ny = _mm_set1_pd(n.y);
  const size_t row_step = g.step;
  const uint8_t* data = g.data;
  for (; k + 1 <= n_steps; k += 2) {
    const __m128d kk = _mm_set_pd(double(k + 1), double(k));
    const __m128d t = _mm_sub_pd(vR, _mm_mul_pd(kk, vstep));
    const __m128d x = _mm_add_pd(qx, _mm_mul_pd(t, nx)), y = _mm_add_pd(qy, _mm_mul_pd(t, ny));
    const __m128i xi = _mm_cvttpd_epi32(x), yi = _mm_cvttpd_epi32(y);  // int(): x, y ≥ 0 here
    const __m128d fx = _mm_sub_pd(x, _mm_cvtepi32_pd(xi)), fy = _mm_sub_pd(y, _mm_cvtepi32_pd(yi));
    const int x0a = _mm_cvtsi128_si32(xi), x0b = _mm_cvtsi128_si32(_mm_shuffle_epi32(xi, 1));
    const int y0a = _mm_cvtsi128_si32(yi), y0b = _mm_cvtsi128_si32(_mm_shuffle_epi32(yi, 1));
    const uint8_t* ra = data + size_t(y0a) * row_step + x0a;
    const uint8_t* rb = data + size_t(y0b) * row_step + x0b;
    const __m128d p00 = _mm_set_pd(rb[0], ra[0]), p01 = _mm_set_pd(rb[1], ra[1]);
    const __m128d p10 = _mm_set_pd(rb[row_step], ra[row_step]), p11 = _mm_set_pd(rb[row_step + 1], ra[row_step + 1]);
    const __m128d gx = _mm_sub_pd(one, fx), gy = _mm_sub_pd(one, fy);
    const __m128d top = _mm_add_pd(_mm_mul_pd(p00, gx), _mm_mul_pd(p01, fx));
    const __m128d bottom = _mm_add_pd(_mm_mul_pd(p10, gx), _mm_mul_pd(p11, fx));
    const __m128 v = _mm_cvtpd_ps(_mm_add_pd(_mm_mul_pd(top, gy), _mm_mul_pd(bottom, fy)));
    _mm_storel_pi(reinterpret_cast<__m64*>(prof + k), v);
  }
#endif
  for (; k <= n_steps; ++k) {
    const double t = R - k * step;
    const double x = q.x + t * n.x, y = q.y + t * n.y;
    const int x0 = int(x), y0 = int(y);
    const uint8_t* r0 = g.ptr<uint8_t>(y0);
    prof[k] = bilinear(r0, r0 + g.step, x0, x0 + 1, x - x0, y - y0);
  }
}

// The upper median v[n/2] of the sorted values, as std::nth_element would leave it there. For
// the short profile tails by counting ranks: the value with fewer than n/2 values below it and
// more than n/2 at or below it. The candidates are tried from the middle of the profile outward
// (along a ramp the median is the middle sample, on a flat tail one near it), and the
// comparisons have no branches and vectorise, where nth_element's partitioning mispredicts.
double median_of(std::vector<float>& v) {
  const size_t n = v.size(), k = n / 2;
  if (n > 256) {
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
  }
  const float* a = v.data();
  for (size_t d = 0; d < 2 * n; ++d) {
    const size_t i = d % 2 ? k - (d + 1) / 2 : k + d / 2;  // k, k − 1, k + 1, k − 2, ...
    if (i >= n) continue;                                  // (k − j wraps round when j > k)
    uint32_t below = 0, at_or_below = 0;
    for (size_t j = 0; j < n; ++j) {
      below += uint32_t(a[j] < a[i]);
      at_or_below += uint32_t(a[j] <= a[i]);
    }
    if (below <= k && k < at_or_below) return a[i];
  }
  return a[k];  // not reached: some value always has rank k
}
}  // namespace

double sharpness_factor(const EdgeRefineResult& r, const EdgeRefineParams& p, cv::Size image) {
  if (!r.found) return 1.0;
  return std::clamp(1.0 - r.transition_px / (p.width_tolerance * image.height), 0.0, 1.0);
}

void refine_on_edges(const cv::Mat& g, const Line& line, const std::vector<cv::Point2d>& boundary,
                     const EdgeRefineParams& p, EdgeRefineWorkspace& ws, EdgeRefineResult& out, EdgeSide from) {
  out.found = false;
  out.line = line;
  out.points.clear();
  out.transition_px = 0;
  if (!p.enabled || boundary.size() < 2 || g.empty()) return;
  const double longer = std::max(g.cols, g.rows);
  const double R = std::max(3.0, p.radius_fraction * longer);
  const int n_steps = int(std::ceil(2 * R));  // samples every R/n along [−R, R] (1 px at most)
  const cv::Point2d n(line.a, line.b);        // unit normal toward the sky
  const size_t stride = std::max<size_t>(1, boundary.size() / size_t(p.max_points));

  std::vector<float>& prof = ws.profile;
  std::vector<float>& tmp = ws.tmp;
  std::vector<cv::Point2d>& moved = ws.moved;
  std::vector<double>& widths = ws.widths;
  prof.resize(size_t(n_steps) + 1);
  moved.clear();
  widths.clear();
  for (size_t i = 0; i < boundary.size(); i += stride) {
    const cv::Point2d q = boundary[i];
    // prof[k] at t = R − k·(2R/n_steps): k = 0 is deepest in the sky.
    const double x_first = q.x + R * n.x, y_first = q.y + R * n.y;
    const double x_last = q.x - R * n.x, y_last = q.y - R * n.y;
    if (std::min(x_first, x_last) >= 0 && std::max(x_first, x_last) < g.cols - 1 && std::min(y_first, y_last) >= 0 &&
        std::max(y_first, y_last) < g.rows - 1) {
      // The whole profile inside the image (the usual case): bilinear without clamping, two
      // samples at a time (SSE2; lane by lane the same operations as bilinear()).
      sample_profile_inside(g, q, n, R, n_steps, prof.data());
    } else {
      for (int k = 0; k <= n_steps; ++k) {
        const double t = R - k * (2 * R / n_steps);
        prof[size_t(k)] = sample(g, q.x + t * n.x, q.y + t * n.y);
      }
    }
    // From the ground: the same search over the reversed profile (k = 0 deepest in the ground).
    const bool reversed = from == EdgeSide::kGround;
    if (reversed) std::reverse(prof.begin(), prof.end());
    const int m = std::max(1, int(0.4 * n_steps));
    tmp.assign(prof.begin(), prof.begin() + m);
    const double sky = median_of(tmp);
    tmp.assign(prof.end() - m, prof.end());
    const double ground = median_of(tmp);
    const double contrast = ground - sky;
    if (std::fabs(contrast) < p.min_contrast) continue;
    const double thr = sky + p.departure * contrast, thr_end = sky + (1 - p.departure) * contrast;
    // First crossing of `level` coming from the sky, as a sub-sample index (−1 if none).
    auto crossing = [&](double level, int from) {
      for (int k = std::max(1, from); k <= n_steps; ++k) {
        const double a = prof[size_t(k - 1)], b = prof[size_t(k)];
        if ((contrast > 0 && b >= level && a < level) || (contrast < 0 && b <= level && a > level))
          return k - 1 + (level - a) / (b - a);
      }
      return -1.0;
    };
    const double k0 = crossing(thr, 1);
    if (k0 < 0) continue;
    const double t_scan = R - k0 * (2 * R / n_steps) - p.footprint_offset_px;
    const double t = reversed ? -t_scan : t_scan;
    moved.emplace_back(q.x + t * n.x, q.y + t * n.y);
    const double k1 = crossing(thr_end, int(std::floor(k0)) + 1);
    widths.push_back(k1 < 0 ? 2 * R : (k1 - k0) * (2 * R / n_steps));
  }
  if (moved.size() < 8) return;
  std::nth_element(widths.begin(), widths.begin() + long(widths.size() / 2), widths.end());
  out.transition_px = widths[widths.size() / 2];

  const BandFitParams band{p.iterations, p.band_fraction * longer, p.min_band_fraction * longer, 8, 0};
  Line fitted = line;
  out.found = fit_line_in_shrinking_band(moved, band, ws.band_fit, fitted, out.points);
  // The refit keeps the input line's sky side: its normal on the same side as the input normal.
  // (A point off the refit line, pushed along the input normal, can land on either side of it.)
  if (out.found) out.line = fitted.a * n.x + fitted.b * n.y >= 0 ? fitted : fitted.flipped();
}

EdgeRefineResult refine_on_edges(const cv::Mat& g, const Line& line, const std::vector<cv::Point2d>& boundary,
                                 const EdgeRefineParams& p) {
  EdgeRefineWorkspace ws;
  EdgeRefineResult out;
  refine_on_edges(g, line, boundary, p, ws, out, EdgeSide::kSky);
  return out;
}

}  // namespace horizon::refine
