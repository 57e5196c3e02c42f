#include "refine/edge_refine.hpp"

#include "geometry/line_fit.hpp"

#include <algorithm>
#include <array>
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
  if (!(floor_quantile >= 0 && floor_quantile < 0.5)) fail("floor_quantile must be in [0, 0.5)");
  if (!(floor_max_tilt >= 0 && floor_max_tilt <= 1)) fail("floor_max_tilt must be in [0, 1]");
  if (!(clipped_level >= 0)) fail("clipped_level must be >= 0");
  if (!(glare_pocket_sigmas > 0)) fail("glare_pocket_sigmas must be > 0");
  if (!(glare_max_span_fraction >= 0 && glare_max_span_fraction <= 1))
    fail("glare_max_span_fraction must be in [0, 1]");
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

// The upper median v[n/2], by std::nth_element (which reorders v).
double median_of(std::vector<double>& v) {
  const auto mid = v.begin() + long(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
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

// The cold sky's edge (EdgeSide::kGround): a thermal sky's radiance climbs all the way to the
// horizon and the sea below it mirrors sky from a few degrees up, so neither end of the profile
// is a level the horizon departs from, and the contrast at the horizon may have either sign.
// What marks the horizon is a break in the profile: the sky is one smooth ramp, the ground
// another, and the horizon is where one ends and the other begins. The break is the split of
// prof[0, n) into two runs, each fitted by a straight line, with the least total squared
// residual (prefix sums: O(n)). The edge is where the profile crosses midway between the two
// fits' values at the break (sub-sample), and its width runs from the `departure` crossing to
// the (1 − departure) one around it. Not found where the step is under min_contrast.
struct ProfileStep {
  bool found = false;
  double t_px = 0;       // the edge's offset along the normal (toward the sky) from the point
  double width_px = 0;   // the transition's width
  double noise_px = -1;  // σ of t_px from the sky's grey-level noise (< 0: not measured)
  bool clipped = false;  // the sky's level is the sensor's top
};
ProfileStep step_in_profile(const std::vector<float>& prof, double R, const EdgeRefineParams& p,
                            std::vector<std::array<double, 2>>& P, std::vector<std::array<double, 2>>& inv) {
  const int n = int(prof.size()), min_run = std::max(4, n / 8);
  ProfileStep out;
  if (n < 2 * min_run) return out;
  // Prefix sums of y and k·y over [0, i). Over m consecutive k the sums of 1, k, k² are known,
  // Σ(k − k̄)² = m(m² − 1)/12, and Σy² is the same for every split, so the split with the least
  // residual is the one whose two lines explain the most: max Σ over both runs of
  // (Σy)²/m + Sxy²/Sxx, with Sxy = Σk·y − k̄·Σy.
  P.resize(size_t(n) + 1);
  P[0] = {0.0, 0.0};
  for (int k = 0; k < n; ++k) {
    const double y = prof[size_t(k)];
    P[size_t(k) + 1] = {P[size_t(k)][0] + y, P[size_t(k)][1] + k * y};
  }
  // 1/m and 12/(m(m² − 1)) for every run length m, so that the scan has no division.
  inv.resize(size_t(n) + 1);
  for (int m = min_run; m <= n; ++m) inv[size_t(m)] = {1.0 / m, 12.0 / (double(m) * (double(m) * m - 1))};
  struct Fit {
    double explained, slope, mean_k, mean_y;
  };
  auto fit = [&](int i, int j) {  // the least-squares line over [i, j), j − i ≥ min_run
    const auto& [inv_m, inv_sxx] = inv[size_t(j - i)];
    const double sy = P[size_t(j)][0] - P[size_t(i)][0], sky = P[size_t(j)][1] - P[size_t(i)][1];
    const double mean_k = 0.5 * (i + j - 1), sxy = sky - mean_k * sy, slope = sxy * inv_sxx;
    return Fit{sy * sy * inv_m + slope * sxy, slope, mean_k, sy * inv_m};
  };
  int best = -1;
  double best_explained = 0;
  for (int c = min_run; c <= n - min_run; ++c) {
    const double e = fit(0, c).explained + fit(c, n).explained;
    if (best < 0 || e > best_explained) best = c, best_explained = e;
  }
  const Fit sky_run = fit(0, best), ground_run = fit(best, n);
  const double at = best - 0.5;
  const double a = sky_run.mean_y + sky_run.slope * (at - sky_run.mean_k),
               b = ground_run.mean_y + ground_run.slope * (at - ground_run.mean_k);
  const double contrast = b - a;
  if (std::fabs(contrast) < p.min_contrast) return out;
  // The first crossing of `level` (from a's side to b's) at or after sample `from`, nearest the
  // break: searched over the samples within 3 of it.
  auto crossing = [&](double level, int lo, int hi) {
    for (int k = std::max(1, lo); k <= std::min(n - 1, hi); ++k) {
      const double p0 = prof[size_t(k - 1)], p1 = prof[size_t(k)];
      if ((contrast > 0 && p0 < level && p1 >= level) || (contrast < 0 && p0 > level && p1 <= level))
        return k - 1 + (level - p0) / (p1 - p0);
    }
    return -1.0;
  };
  const double step = 2 * R / (n - 1);
  const double mid = crossing(a + 0.5 * contrast, best - 3, best + 3);
  out.t_px = R - (mid >= 0 ? mid : at) * step;
  const double lo = crossing(a + p.departure * contrast, best - 3, best + 3);
  const double hi = crossing(a + (1 - p.departure) * contrast, best - 3, best + 3);
  out.width_px = (lo >= 0 && hi >= lo ? hi - lo : 6.0) * step;
  out.found = true;
  return out;
}
}  // namespace

double sharpness_factor(const EdgeRefineResult& r, const EdgeRefineParams& p, cv::Size image) {
  if (!r.found) return 1.0;
  return std::clamp(1.0 - r.transition_px / (p.width_tolerance * image.height), 0.0, 1.0);
}

namespace {
// The grey-level profile along the normal n through q: prof[k] at t = R − k·(2R/n_steps), so
// k = 0 lies deepest in the sky.
void read_profile(const cv::Mat& g, cv::Point2d q, cv::Point2d n, double R, int n_steps, std::vector<float>& prof) {
  prof.resize(size_t(n_steps) + 1);
  const double x_first = q.x + R * n.x, y_first = q.y + R * n.y;
  const double x_last = q.x - R * n.x, y_last = q.y - R * n.y;
  if (std::min(x_first, x_last) >= 0 && std::max(x_first, x_last) < g.cols - 1 && std::min(y_first, y_last) >= 0 &&
      std::max(y_first, y_last) < g.rows - 1) {
    // The whole profile inside the image (the usual case): bilinear without clamping, two
    // samples at a time (SSE2; lane by lane the same operations as bilinear()).
    sample_profile_inside(g, q, n, R, n_steps, prof.data());
    return;
  }
  for (int k = 0; k <= n_steps; ++k) {
    const double t = R - k * (2 * R / n_steps);
    prof[size_t(k)] = sample(g, q.x + t * n.x, q.y + t * n.y);
  }
}

// Daylight (EdgeSide::kSky): the first place, coming from the sky's end, where the profile
// leaves the sky's level by `departure` of the contrast between the two ends' levels. Returns
// the edge's place// (k = 0 deepest in the sky) as the offset t along the normal, and the transition's width.
ProfileStep departure_in_profile(std::vector<float>& prof, std::vector<float>& tmp, const EdgeRefineParams& p, double R,
                                 bool with_noise) {
  ProfileStep out;
  const int n_steps = int(prof.size()) - 1;
  const int m = std::max(1, int(0.4 * n_steps));
  tmp.assign(prof.begin(), prof.begin() + m);
  const double sky = median_of(tmp);
  // The sky's grey-level noise: its mean absolute deviation · √(π/2) = σ, in four partial sums
  // so that the additions need not wait on one another.
  const float sky_f = float(sky);
  float mad[4] = {0, 0, 0, 0};
  int k = 0;
  for (; with_noise && k + 4 <= m; k += 4)
    for (int j = 0; j < 4; ++j) mad[j] += std::fabs(tmp[size_t(k + j)] - sky_f);
  for (; with_noise && k < m; ++k) mad[0] += std::fabs(tmp[size_t(k)] - sky_f);
  const double sigma_grey = 1.2533 * double(mad[0] + mad[1] + mad[2] + mad[3]) / double(m);
  tmp.assign(prof.end() - m, prof.end());
  const double ground = median_of(tmp);
  const double contrast = ground - sky;
  if (std::fabs(contrast) < p.min_contrast) return out;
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
  if (k0 < 0) return out;
  // A sampled profile leaves the sky level before the edge does (EdgeRefineParams).
  const double t_scan = R - k0 * (2 * R / n_steps) - p.footprint_offset_px;
  out.t_px = t_scan;
  const double k1 = crossing(thr_end, int(std::floor(k0)) + 1);
  out.width_px = k1 < 0 ? 2 * R : (k1 - k0) * (2 * R / n_steps);
  // The crossing moves by the grey noise over the profile's slope there, taken as the
  // transition's mean slope: (1 − 2·departure)·contrast over its width.
  if (with_noise) out.noise_px = sigma_grey * out.width_px / ((1 - 2 * p.departure) * std::fabs(contrast));
  out.clipped = sky >= p.clipped_level;
  out.found = true;
  return out;
}
}  // namespace

namespace {
// Each boundary point (every `stride`-th) moved along the line's normal to the edge its profile
// of half-length R shows: ws.moved, with the transitions' widths in ws.widths.
void move_points(const cv::Mat& g, const Line& line, const std::vector<cv::Point2d>& boundary,
                 const EdgeRefineParams& p, double R, EdgeSide from, size_t max_points, EdgeRefineWorkspace& ws) {
  const int n_steps = int(std::ceil(2 * R));  // samples every R/n along [−R, R] (1 px at most)
  const cv::Point2d n(line.a, line.b);        // unit normal toward the sky
  const size_t stride = std::max<size_t>(1, boundary.size() / max_points);
  ws.moved.clear();
  ws.widths.clear();
  ws.noises.clear();
  ws.unclipped.clear();
  ws.clipped.clear();
  ws.unclipped_widths.clear();
  for (size_t i = 0; i < boundary.size(); i += stride) {
    const cv::Point2d q = boundary[i];
    read_profile(g, q, n, R, n_steps, ws.profile);
    const ProfileStep st = from == EdgeSide::kGround
                               ? step_in_profile(ws.profile, R, p, ws.prefix, ws.inverse)
                               : departure_in_profile(ws.profile, ws.tmp, p, R, i % (4 * stride) == 0);
    if (!st.found) continue;
    ws.moved.emplace_back(q.x + st.t_px * n.x, q.y + st.t_px * n.y);
    (st.clipped ? ws.clipped : ws.unclipped).push_back(ws.moved.back());
    ws.widths.push_back(st.width_px);
    if (!st.clipped) ws.unclipped_widths.push_back(st.width_px);
    if (st.noise_px >= 0) ws.noises.push_back(st.noise_px);
  }
}

// Clipped points (EdgeRefineParams::clipped_level) whose median lies on the ground side of the
// line the rest give, beyond glare_pocket_sigmas robust σ of the rest's residuals (and 1 px),
// are the pocket a low sun's glare leaves: glare only lifts the ground, so it only ever lowers a
// clipped edge. The glare saturates a disc about the sun, so the pocket is no deeper than half
// its chord along the line, and it covers only a part of the view. A clipped majority that
// stretches over more of the line (glare_max_span_fraction) is the exposure's, and a clipped
// edge on the rest's line is the horizon. On a pocket `fitted` and `inliers` are the rest's,
// and true is returned.
bool fit_without_glare_pocket(const BandFitParams& band, const Line& start, const EdgeRefineParams& p, double longer,
                              EdgeRefineWorkspace& ws, Line& fitted, std::vector<cv::Point2d>& inliers) {
  if (ws.clipped.size() < 8 || ws.unclipped.size() < 8) return false;
  const double stretch = span_along(start, ws.clipped);
  if (ws.clipped.size() >= ws.unclipped.size() && stretch > p.glare_max_span_fraction * longer) return false;
  Line rest = start;
  if (!fit_line_in_shrinking_band(ws.unclipped, band, ws.band_fit, rest, ws.rest_inliers)) return false;
  if (rest.a * start.a + rest.b * start.b < 0) rest = rest.flipped();  // the sky positive
  ws.residuals.clear();
  for (const cv::Point2d& q : ws.rest_inliers) ws.residuals.push_back(std::fabs(rest.signed_distance(q)));
  const double sigma = 1.4826 * median_of(ws.residuals);
  ws.residuals.clear();
  for (const cv::Point2d& q : ws.clipped) ws.residuals.push_back(rest.signed_distance(q));
  const double depth = -median_of(ws.residuals);
  if (depth <= std::max(p.glare_pocket_sigmas * sigma, 1.0) || depth > 0.5 * stretch) return false;
  fitted = rest;
  inliers.swap(ws.rest_inliers);
  return true;
}

// The line through ws.moved (total least squares in a shrinking band), its sky side that of
// `line`, and the median transition width. The first band lies around `line`, or with
// `recentre` around `line` moved to the points' median offset from it (a cold sky's break may
// lie farther from the segmentation's boundary than the band is wide).
void fit_moved(const Line& line, double longer, const EdgeRefineParams& p, bool recentre, EdgeRefineWorkspace& ws,
               EdgeRefineResult& out) {
  out.found = false;
  out.line = line;
  out.points.clear();
  out.glare_pocket = false;
  if (ws.moved.size() < 8) return;
  out.transition_px = median_of(ws.widths);
  const BandFitParams band{p.iterations, p.band_fraction * longer, p.min_band_fraction * longer, 8, 0};
  Line fitted = line;
  if (recentre) {
    ws.band_fit.res.clear();
    for (const cv::Point2d& q : ws.moved) ws.band_fit.res.push_back(line.signed_distance(q));
    fitted.c -= median_of(ws.band_fit.res);
  }
  const Line start = fitted;
  out.found = fit_line_in_shrinking_band(ws.moved, band, ws.band_fit, fitted, out.points);
  if (out.found && fit_without_glare_pocket(band, start, p, longer, ws, fitted, out.points)) {
    out.glare_pocket = true;
    out.transition_px = median_of(ws.unclipped_widths);
  }
  // The refit keeps the input line's sky side: its normal on the same side as the input normal.
  // (A point off the refit line, pushed along the input normal, can land on either side of it.)
  if (out.found) out.line = fitted.a * line.a + fitted.b * line.b >= 0 ? fitted : fitted.flipped();
  out.band_line = out.line;
  if (!out.found || !(p.floor_quantile > 0)) return;
  FloorFitParams fp{p.floor_quantile, p.band_fraction * longer};
  // The median point's σ from the grey-level noise (none measured: a cold sky's).
  if (!ws.noises.empty()) fp.edge_noise_px = median_of(ws.noises);
  // Without the clipped points (EdgeRefineParams::clipped_level), parallel if any were dropped.
  fp.max_tilt = ws.unclipped.size() == ws.moved.size() ? p.floor_max_tilt : 0.0;
  if (ws.unclipped.size() < 8) return;
  const FloorFit floor = fit_line_floor(ws.unclipped, out.line, fp, ws.floor_fit);
  if (floor.valid) out.line = floor.line;
}
}  // namespace

// The points are moved to the edge and the line refitted through them. A cold sky's break
// (EdgeSide::kGround) is then sought again on profiles of half the length centred on that line:
// the sky's ramp and the ground's then both fill half of each profile, where the segmentation's
// boundary may lie deep in a sea that mirrors the sky and leave the sky's ramp short.
void refine_on_edges(const cv::Mat& g, const Line& line, const std::vector<cv::Point2d>& boundary,
                     const EdgeRefineParams& p, EdgeRefineWorkspace& ws, EdgeRefineResult& out, EdgeSide from) {
  out.found = false;
  out.line = line;
  out.points.clear();
  out.transition_px = 0;
  out.glare_pocket = false;
  if (!p.enabled || boundary.size() < 2 || g.empty()) return;
  const double longer = std::max(g.cols, g.rows);
  const double R = std::max(3.0, p.radius_fraction * longer);
  // A cold sky's first pass only centres the second: a quarter of the points do.
  const size_t max_points = size_t(p.max_points);
  move_points(g, line, boundary, p, R, from,
              from == EdgeSide::kGround ? std::min(max_points, boundary.size() / 4 + 8) : max_points, ws);
  fit_moved(line, longer, p, from == EdgeSide::kGround, ws, out);
  if (!out.found || from != EdgeSide::kGround) return;
  const Line first = out.line;
  ws.centred.clear();
  for (const cv::Point2d& q : boundary)
    ws.centred.push_back(q - first.signed_distance(q) * cv::Point2d(first.a, first.b));
  move_points(g, first, ws.centred, p, std::max(3.0, 0.5 * R), from, max_points, ws);
  EdgeRefineResult second;
  std::swap(second.points, ws.second_points);
  fit_moved(first, longer, p, false, ws, second);
  if (second.found) std::swap(out, second);
  std::swap(second.points, ws.second_points);
}

EdgeRefineResult refine_on_edges(const cv::Mat& g, const Line& line, const std::vector<cv::Point2d>& boundary,
                                 const EdgeRefineParams& p, EdgeSide from) {
  EdgeRefineWorkspace ws;
  EdgeRefineResult out;
  refine_on_edges(g, line, boundary, p, ws, out, from);
  return out;
}

}  // namespace horizon::refine
