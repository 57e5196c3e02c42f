#include "polar/sun_vector.hpp"

#include "horizon/angles.hpp"
#include "horizon/attitude.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/core/hal/intrin.hpp>

namespace horizon::polar {

void SunVectorParams::validate() const {
  if (!(min_dop >= 0 && min_dop < 1)) throw Error("heading: min_dop must be in [0, 1)");
  if (blocks_x < 2 || blocks_y < 2 || blocks_x * blocks_y > 64)
    throw Error("heading: the jackknife grid must be at least 2 x 2 and at most 64 blocks");
  if (reweightings < 0 || reweightings > 10) throw Error("heading: reweightings must be in [0, 10]");
  if (!(cauchy_scale > 0)) throw Error("heading: cauchy_scale must be > 0");
  if (pixel_step < 1 || pixel_step > 16) throw Error("heading: pixel_step must be in [1, 16]");
}

namespace {

// Camera → level frame (heading 0): seed 001 eq. 22 and its transfer matrix.
cv::Matx33d camera_to_level(const CameraModel& cam, const Attitude& level) {
  return rot_y(level.pitch_deg * kRadPerDeg) * rot_x(level.roll_deg * kRadPerDeg) * cam.R_body_cam;
}

// The sweep's lanes: OpenCV's universal 128-bit SIMD (SSE2, NEON), with scalar floats for a
// row's tail, for pixel_step > 1, and where neither is compiled in. One kernel serves both.
template <class T>
T splat(float f);
template <>
inline float splat<float>(float f) {
  return f;
}
inline float vsqrt(float a) { return std::sqrt(a); }
inline float vmax(float a, float b) { return std::max(a, b); }
inline float hsum(float a) { return a; }
#if CV_SIMD128
using VF = cv::v_float32x4;
template <>
inline VF splat<VF>(float f) {
  return cv::v_setall_f32(f);
}
inline VF vsqrt(const VF& a) { return cv::v_sqrt(a); }
inline VF vmax(const VF& a, const VF& b) { return cv::v_max(a, b); }
inline float hsum(const VF& a) { return cv::v_reduce_sum(a); }
#endif

// What a sweep needs besides the image: the pixel → normalised coordinates map (pinhole), the
// Stokes noise, and for a reweighting pass the sun in camera axes and 1/scale².
struct SweepConst {
  float x_scale, x_offset, y_scale, y_offset;  // x_n = x·x_scale + x_offset, likewise y_n
  float var_qu, min_dop;
  float s0 = 0, s1 = 0, s2 = 0, t = 0;
};

// One run of pixels' sums in lanes: the corrected scatter S (xx, xy, xz, yy, yz, zz), and in
// the first pass the raw scatter Σ w ê êᵀ (the residual), the DoP sum and the pixel count.
template <class T>
struct Acc {
  T s[6], raw[6], sw, dop, n;
  Acc() {
    for (int i = 0; i < 6; ++i) s[i] = raw[i] = splat<T>(0);
    sw = dop = n = splat<T>(0);
  }
};

// One pixel (or one lane of them): keep is 1 for a used pixel, else 0. The first pass weighs by
// w = Q² + U²; a reweighting pass by (Q² + U²)/sin²γ times the Cauchy factor 1/(1 + z²),
// z = (s·ê)·√((Q² + U²)/sin²γ)/scale, folded into one division (sin²γ floored at 0.01).
template <bool kFirst, class T>
inline void add_pixel(const T& q, const T& u, const T& keep, const T& dop, const T& xn, const T& yn,
                      const SweepConst& k, Acc<T>& a) {
  const T one = splat<T>(1), two = splat<T>(2), n2 = q * q + u * u, P = vsqrt(n2), al = P + q, be = P - q;
  const T nm02 = al * xn + u * yn, nm12 = be * yn + u * xn, m22 = al * xn * xn + be * yn * yn + two * u * xn * yn;
  const T D = vmax(al + be + m22, splat<T>(1e-30f)), iD = one / D;  // tr m
  const T v2 = one + xn * xn + yn * yn, w0 = n2 * keep;
  T wD;  // w / tr m
  if constexpr (kFirst) {
    wD = w0 * iD;
  } else {
    const T s0 = splat<T>(k.s0), s1 = splat<T>(k.s1), s2 = splat<T>(k.s2);
    const T sa = s0 - s2 * xn, sb = s1 - s2 * yn, sv = s0 * xn + s1 * yn + s2;
    const T Z = sa * sa * al + sb * sb * be + two * sa * sb * u;  // (s·ê)² tr m
    const T den = D * vmax(splat<T>(0.01f) * v2, v2 - sv * sv) + splat<T>(k.t) * w0 * v2 * Z;
    wD = w0 * v2 / den;
  }
  // S += w ê êᵀ − w var(A) |de/dA|² (I − r̂ r̂ᵀ − ê êᵀ), with j = w var(A) |de/dA|² / |v|².
  const T j = wD * iD * splat<T>(k.var_qu), h = j * v2, g = wD + h * iD;
  a.s[0] += g * al - h + j * xn * xn;
  a.s[1] += g * u + j * xn * yn;
  a.s[2] += j * xn - g * nm02;
  a.s[3] += g * be - h + j * yn * yn;
  a.s[4] += j * yn - g * nm12;
  a.s[5] += g * m22 - h + j;
  a.sw += wD * D;
  if constexpr (kFirst) {
    a.raw[0] += wD * al, a.raw[1] += wD * u, a.raw[3] += wD * be, a.raw[5] += wD * m22;
    a.raw[2] += splat<T>(0) - wD * nm02, a.raw[4] += splat<T>(0) - wD * nm12;
    a.dop += dop * keep, a.n += keep;
  }
}

// One image row's pointers and its normalised y.
struct RowView {
  const float *Q, *U, *D;
  const uint8_t* ok;
  float yn;
};

#if CV_SIMD128
// Four lanes of the pixels x, x + step, x + 2·step, x + 3·step (kUnit: step is 1).
template <bool kUnit>
inline VF lanes(const float* v, int x, int step) {
  if constexpr (kUnit) return cv::v_load(v + x);
  return VF(v[x], v[x + step], v[x + 2 * step], v[x + 3 * step]);
}
template <bool kUnit>
inline VF lanes(const uint8_t* v, int x, int step) {
  if constexpr (kUnit) return cv::v_cvt_f32(cv::v_reinterpret_as_s32(cv::v_load_expand_q(v + x)));
  return VF(v[x], v[x + step], v[x + 2 * step], v[x + 3 * step]);
}

// The pixels x0, x0 + step, … < x1 of one row, four at a time, into `a`; returns the first
// pixel left for the scalar tail.
template <bool kFirst, bool kUnit>
int sweep_lanes(const RowView& r, int x, int x1, int step, const SweepConst& k, Acc<VF>& a) {
  const VF lane = VF(0, 1, 2, 3) * splat<VF>(float(step)), zero = splat<VF>(0), one = splat<VF>(1);
  const VF min_dop = splat<VF>(k.min_dop), yn = splat<VF>(r.yn), xs = splat<VF>(k.x_scale), xo = splat<VF>(k.x_offset);
  for (; x + 3 * step < x1; x += 4 * step) {
    const VF d = lanes<kUnit>(r.D, x, step);
    const VF keep = cv::v_select((lanes<kUnit>(r.ok, x, step) > zero) & (d >= min_dop), one, zero);
    const VF xn = (splat<VF>(float(x)) + lane) * xs + xo;
    add_pixel<kFirst>(lanes<kUnit>(r.Q, x, step), lanes<kUnit>(r.U, x, step), keep, d, xn, yn, k, a);
  }
  return x;
}
#endif

// The pixels x0, x0 + step, … < x1 of one row, summed into `out`.
template <bool kFirst>
void sweep_run(const RowView& r, int x0, int x1, int step, const SweepConst& k, Acc<float>& out) {
  int x = x0;
#if CV_SIMD128
  Acc<VF> a;
  x = step == 1 ? sweep_lanes<kFirst, true>(r, x, x1, step, k, a) : sweep_lanes<kFirst, false>(r, x, x1, step, k, a);
  for (int i = 0; i < 6; ++i) out.s[i] += hsum(a.s[i]), out.raw[i] += hsum(a.raw[i]);
  out.sw += hsum(a.sw), out.dop += hsum(a.dop), out.n += hsum(a.n);
#endif
  for (; x < x1; x += step) {
    const float keep = r.ok[x] && r.D[x] >= k.min_dop ? 1.f : 0.f;
    add_pixel<kFirst>(r.Q[x], r.U[x], keep, r.D[x], x * k.x_scale + k.x_offset, r.yn, k, out);
  }
}

// The sums of the blocks of the jackknife's grid, in doubles.
struct BlockSums {
  std::array<std::array<double, 15>, 64> b{};  // s[6], raw[6], sw, dop, n
  void add(int block, const Acc<float>& a) {
    std::array<double, 15>& t = b[size_t(block)];
    for (int i = 0; i < 6; ++i) t[size_t(i)] += a.s[i], t[size_t(6 + i)] += a.raw[i];
    t[12] += a.sw, t[13] += a.dop, t[14] += a.n;
  }
  double total(int index, int blocks) const {
    double s = 0;
    for (int k = 0; k < blocks; ++k) s += b[size_t(k)][size_t(index)];
    return s;
  }
};

// Steps 1 and 2: every used pixel (every pixel_step-th row and column), row by row and block by
// block, summed per block.
template <bool kFirst>
void sweep(const StokesImage& st, const SweepConst& k, const SunVectorParams& p, BlockSums& sums) {
  const int W = st.valid.cols, H = st.valid.rows, step = p.pixel_step;
  std::array<int, 65> xs{};  // the first column of each block: x · blocks_x / W ≥ b
  for (int b = 0; b <= p.blocks_x; ++b) xs[size_t(b)] = (b * W + p.blocks_x - 1) / p.blocks_x;
  sums = BlockSums{};
  for (int y = 0; y < H; y += step) {
    const RowView r{st.Q.ptr<float>(y), st.U.ptr<float>(y), st.dop.ptr<float>(y), st.valid.ptr<uint8_t>(y),
                    float(y) * k.y_scale + k.y_offset};
    const int by = y * p.blocks_y / H;
    for (int bx = 0; bx < p.blocks_x; ++bx) {
      Acc<float> a;
      sweep_run<kFirst>(r, (xs[size_t(bx)] + step - 1) / step * step, xs[size_t(bx) + 1], step, k, a);
      sums.add(by * p.blocks_x + bx, a);
    }
  }
}

SweepConst sweep_constants(const StokesImage& st, const CameraModel& cam, const SunVectorParams& p) {
  SweepConst k{};
  k.x_scale = float(1 / cam.fx), k.x_offset = float(-cam.cx / cam.fx);
  k.y_scale = float(1 / cam.fy), k.y_offset = float(-cam.cy / cam.fy);
  k.var_qu = float(st.qu_noise * st.qu_noise), k.min_dop = float(p.min_dop);
  return k;
}

// The blocks' corrected scatter turned into the level frame by M (block_scatter), and their total.
cv::Matx33d level_scatter(const BlockSums& sums, const cv::Matx33d& M, int blocks,
                          std::vector<cv::Matx33d>& block_scatter) {
  block_scatter.resize(size_t(blocks));
  cv::Matx33d total = cv::Matx33d::zeros();
  for (int k = 0; k < blocks; ++k) {
    const std::array<double, 15>& a = sums.b[size_t(k)];
    const cv::Matx33d S_cam(a[0], a[1], a[2], a[1], a[3], a[4], a[2], a[4], a[5]);
    block_scatter[size_t(k)] = M * S_cam * M.t();
    total += block_scatter[size_t(k)];
  }
  return total;
}

// An even grid of about 3000 used pixels, for the robust scale and the DoP vote.
void sample_pixels(const StokesImage& st, const SweepConst& k, int step, double used, std::vector<SkyPixel>& out) {
  const int g = step * std::max(1, int(std::sqrt(used / 3000)));
  out.clear();
  for (int y = 0; y < st.valid.rows; y += g) {
    const uint8_t* ok = st.valid.ptr<uint8_t>(y);
    const float *Q = st.Q.ptr<float>(y), *U = st.U.ptr<float>(y), *D = st.dop.ptr<float>(y);
    const float yn = float(y) * k.y_scale + k.y_offset;
    for (int x = 0; x < st.valid.cols; x += g) {
      const float q = Q[x], u = U[x], n2 = q * q + u * u;
      if (!ok[x] || D[x] < k.min_dop || !(n2 > 0)) continue;
      // (cos A, sin A) from (cos 2A, sin 2A) = (Q, U)/√n2 by the half-angle formulas (e's sign is free).
      const float c2 = q / std::sqrt(n2), ca = std::sqrt(std::max(0.f, 0.5f * (1 + c2))),
                  sa = std::copysign(std::sqrt(std::max(0.f, 0.5f * (1 - c2))), u);
      const float xn = float(x) * k.x_scale + k.x_offset, ez = -(ca * xn + sa * yn);
      const float ie = 1 / std::sqrt(1 + ez * ez), ir = 1 / std::sqrt(1 + xn * xn + yn * yn);
      out.push_back({ca * ie, sa * ie, ez * ie, xn * ir, yn * ir, ir, n2, D[x]});
    }
  }
}

// The Cauchy factor's scale: cauchy_scale × the robust σ (1.4826 · median) of the residuals in
// units of their own σ, over the sample.
float robust_scale(const std::vector<SkyPixel>& px, const cv::Vec3f& s, double cauchy_scale,
                   std::vector<float>& residuals) {
  residuals.clear();
  for (const SkyPixel& q : px) {
    const float cg = s[0] * q.rx + s[1] * q.ry + s[2] * q.rz, sin2 = std::max(0.01f, 1 - cg * cg);
    residuals.push_back(std::fabs((s[0] * q.ex + s[1] * q.ey + s[2] * q.ez) * std::sqrt(q.w / sin2)));
  }
  auto mid = residuals.begin() + long(residuals.size() / 2);
  std::nth_element(residuals.begin(), mid, residuals.end());
  return std::max(1e-12f, float(cauchy_scale * 1.4826) * *mid);
}

cv::Vec3d on_cone(double phi, double el_rad) {
  return {std::cos(el_rad) * std::cos(phi), std::cos(el_rad) * std::sin(phi), -std::sin(el_rad)};
}
double cone_cost(const cv::Matx33d& S, double phi, double el_rad) {
  const cv::Vec3d s = on_cone(phi, el_rad);
  return s.dot(S * s);
}

// Golden-section search of the cone cost on [a, b].
double refine_on_cone(const cv::Matx33d& S, double el, double a, double b) {
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - g * (b - a), d = a + g * (b - a), fc = cone_cost(S, c, el), fd = cone_cost(S, d, el);
  for (int it = 0; it < 60 && b - a > 1e-7; ++it) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - g * (b - a), fc = cone_cost(S, c, el);
    } else {
      a = c, c = d, fc = fd, d = a + g * (b - a), fd = cone_cost(S, d, el);
    }
  }
  return 0.5 * (a + b);
}

// Step 3: the local minima of the cost on the sun's cone (φ, rad), lowest first (at most two).
std::array<double, 2> cone_minima(const cv::Matx33d& S, double el, int& found) {
  constexpr int kScan = 72;
  std::array<double, kScan> f{};
  for (int i = 0; i < kScan; ++i) f[size_t(i)] = cone_cost(S, 2 * kPi * i / kScan, el);
  std::array<std::pair<double, double>, 2> best{{{1e300, 0}, {1e300, 0}}};
  found = 0;
  const double step = 2 * kPi / kScan;
  for (int i = 0; i < kScan; ++i) {
    const double fi = f[size_t(i)];
    if (fi > f[size_t((i + kScan - 1) % kScan)] || fi > f[size_t((i + 1) % kScan)]) continue;
    const double phi = refine_on_cone(S, el, (i - 1) * step, (i + 1) * step);
    const std::pair<double, double> m{cone_cost(S, phi, el), phi};
    if (m < best[0]) {
      best[1] = best[0];
      best[0] = m;
    } else if (m < best[1]) {
      best[1] = m;
    }
    ++found;
  }
  found = std::min(found, 2);
  return {best[0].second, best[1].second};
}

// The Rayleigh DoP pattern's misfit for the sun at s (camera axes) over the sample: the best
// δmax, then the mean square.
double dop_misfit(const std::vector<SkyPixel>& px, const cv::Vec3d& s) {
  double sxy = 0, sxx = 0, syy = 0;
  int n = 0;
  for (size_t i = 0; i < px.size(); ++i) {
    const double cg = s[0] * px[i].rx + s[1] * px[i].ry + s[2] * px[i].rz, m = (1 - cg * cg) / (1 + cg * cg);
    sxy += m * px[i].dop;
    sxx += m * m;
    syy += double(px[i].dop) * px[i].dop;
    ++n;
  }
  return sxx > 0 ? (syy - sxy * sxy / sxx) / n : 1.0;
}

// Of the cone's minima, the sun's: the lower cost, unless a second minimum about 180° away is
// within reach, when the DoP pattern votes too (the AoP alone cannot tell ψ from ψ + 180° for a
// sun on the horizon).
double choose_phi(const cv::Matx33d& S, double sum_w, double el, const std::vector<SkyPixel>& px,
                  const cv::Matx33d& M) {
  int found = 0;
  const std::array<double, 2> m = cone_minima(S, el, found);
  if (found < 2 || std::fabs(std::remainder(m[1] - m[0], 2 * kPi)) < 150 * kRadPerDeg) return m[0];
  auto score = [&](double phi) {
    return cone_cost(S, phi, el) / sum_w + 0.5 * dop_misfit(px, M.t() * on_cone(phi, el));
  };
  return score(m[1]) < score(m[0]) ? m[1] : m[0];
}

double heading_of(double phi, const SunPosition& sun) {
  return std::fmod(std::fmod(sun.azimuth_deg - phi * kDegPerRad, 360.0) + 360.0, 360.0);
}

// Step 5: the delete-one-block jackknife of the heading, each refit started at φ.
double jackknife_sigma_deg(const cv::Matx33d& S, const std::vector<cv::Matx33d>& blocks, double phi, double el,
                           int& used) {
  std::vector<double> phis;
  for (const auto& B : blocks) {
    if (B(0, 0) + B(1, 1) + B(2, 2) <= 0) continue;
    const double p = refine_on_cone(S - B, el, phi - 0.5, phi + 0.5);
    phis.push_back(std::remainder(p - phi, 2 * kPi));
  }
  used = int(phis.size());
  if (used < 2) return 180;
  double mean = 0, var = 0;
  for (double d : phis) mean += d / used;
  for (double d : phis) var += (d - mean) * (d - mean);
  return std::sqrt(double(used - 1) / used * var) * kDegPerRad;
}

}  // namespace

void fit_sun_vector(const StokesImage& st, const CameraModel& cam, const Attitude& level, const SunPosition& sun,
                    const SunVectorParams& p, SunVectorWorkspace& ws, SunVectorFit& out) {
  p.validate();
  out = SunVectorFit{};
  const cv::Matx33d M = camera_to_level(cam, level);
  SweepConst k = sweep_constants(st, cam, p);
  BlockSums first, sums;
  sweep<true>(st, k, p, first);
  const int blocks = p.blocks_x * p.blocks_y;
  const double used = first.total(14, blocks);
  if (used < 10) return;
  sample_pixels(st, k, p.pixel_step, used, ws.sample);
  const double el = sun.elevation_deg * kRadPerDeg;
  cv::Matx33d S = level_scatter(first, M, blocks, ws.block_scatter);
  double sum_w = first.total(12, blocks), phi = 0;
  for (int pass = 0;; ++pass) {
    phi = choose_phi(S, sum_w, el, ws.sample, M);
    if (pass == p.reweightings) break;
    const cv::Vec3f s_cam(M.t() * on_cone(phi, el));
    const float scale = robust_scale(ws.sample, s_cam, p.cauchy_scale, ws.residuals);
    k.s0 = s_cam[0], k.s1 = s_cam[1], k.s2 = s_cam[2], k.t = 1 / (scale * scale);
    sweep<false>(st, k, p, sums);
    S = level_scatter(sums, M, blocks, ws.block_scatter);
    sum_w = sums.total(12, blocks);
  }
  out.heading_deg = heading_of(phi, sun);
  out.heading_sigma_deg = jackknife_sigma_deg(S, ws.block_scatter, phi, el, out.blocks);
  // Uncompensated: the E-vectors turned from the level frame to the camera's (R = M_flat·Mᵀ), so
  // their scatter is R S Rᵀ.
  const cv::Matx33d R = camera_to_level(cam, Attitude{0, 0}) * M.t();
  int found = 0;
  out.uncompensated_heading_deg = heading_of(cone_minima(R * S * R.t(), el, found)[0], sun);
  // The free eigenvector (smallest eigenvalue), turned toward the sky.
  cv::Matx31d values;
  cv::Matx33d vectors;
  cv::eigen(S, values, vectors);
  cv::Vec3d s_free(vectors(2, 0), vectors(2, 1), vectors(2, 2));
  if (s_free[2] > 0) s_free = -s_free;
  out.free_elevation_deg = std::asin(std::clamp(-s_free[2], -1.0, 1.0)) * kDegPerRad;
  // Residual and DoP over the pixels, with their base weights: sᵀ (Σ w ê êᵀ) s / Σ w.
  const cv::Vec3d s = M.t() * on_cone(phi, el);
  cv::Matx33d raw;
  for (int i = 0, c = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j, ++c) raw(i, j) = raw(j, i) = first.total(6 + c, blocks);
  const double r2 = std::max(0.0, s.dot(raw * s)) / first.total(12, blocks);
  out.residual_deg = std::asin(std::min(1.0, std::sqrt(r2))) * kDegPerRad;
  out.dop = first.total(13, blocks) / used;
  out.pixels = int(std::lround(used));
  out.valid = std::isfinite(out.heading_deg) && std::isfinite(out.heading_sigma_deg);
}

}  // namespace horizon::polar
