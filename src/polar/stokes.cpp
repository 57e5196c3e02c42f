// Stokes analysis of a sky camera behind polarizers (seed 001, Section 3).
#include "horizon/angles.hpp"
#include "horizon/polar.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core/hal/intrin.hpp>

namespace horizon {

void StokesParams::validate() const {
  if (min_level < 0 || max_level > 255 || min_level >= max_level)
    throw Error("Stokes: need 0 <= min_level < max_level <= 255");
}

namespace {

// One row of the four polarizer images, 0°, 45°, 90°, 135°: four plain rows (stride 1), or a
// mosaic's two rows (stride 2; row 0 = 90°, 45°; row 1 = 135°, 0°), read in place.
struct PolarRow {
  const uint8_t *a0, *a45, *a90, *a135;
  int stride;
};
struct RowOut {
  float *I, *Q, *U, *P;
  uint8_t* V;
};

// One pixel: returns the redundancy's square ((I0 + I90) − (I45 + I135))² if valid, else 0.
inline int stokes_pixel(int a, int b, int c, int d, const StokesParams& p, const RowOut& o, int x) {
  const int lo = std::min(std::min(a, b), std::min(c, d)), hi = std::max(std::max(a, b), std::max(c, d));
  const float i = 0.5f * float(a + b + c + d);  // I = (I0 + I45 + I90 + I135)/2
  const float q = float(a - c);                 // Q = I0 − I90
  const float u = float(b - d);                 // U = I45 − I135
  o.I[x] = i, o.Q[x] = q, o.U[x] = u;
  o.P[x] = i > 0 ? std::sqrt(q * q + u * u) / i : 0.f;  // DoP = √(Q² + U²)/I
  const bool ok = lo > p.min_level && hi < p.max_level;
  o.V[x] = ok ? 255 : 0;
  const int rho = (a + c) - (b + d);
  return ok ? rho * rho : 0;
}

#if CV_SIMD128
// Four float lanes of I, Q, U and the DoP from 16-bit lanes of the four images.
inline void stokes_quarter(const cv::v_uint32x4& a, const cv::v_uint32x4& b, const cv::v_uint32x4& c,
                           const cv::v_uint32x4& d, const RowOut& o, int x) {
  using namespace cv;
  const v_float32x4 fa = v_cvt_f32(v_reinterpret_as_s32(a)), fb = v_cvt_f32(v_reinterpret_as_s32(b)),
                    fc = v_cvt_f32(v_reinterpret_as_s32(c)), fd = v_cvt_f32(v_reinterpret_as_s32(d));
  const v_float32x4 i = v_setall_f32(0.5f) * (fa + fb + fc + fd), q = fa - fc, u = fb - fd, zero = v_setzero_f32();
  v_store(o.I + x, i);
  v_store(o.Q + x, q);
  v_store(o.U + x, u);
  v_store(o.P + x, v_select(i > zero, v_sqrt(q * q + u * u) / i, zero));
}
inline void stokes_eighth(const cv::v_uint16x8& a, const cv::v_uint16x8& b, const cv::v_uint16x8& c,
                          const cv::v_uint16x8& d, const RowOut& o, int x) {
  cv::v_uint32x4 a0, a1, b0, b1, c0, c1, d0, d1;
  cv::v_expand(a, a0, a1), cv::v_expand(b, b0, b1), cv::v_expand(c, c0, c1), cv::v_expand(d, d0, d1);
  stokes_quarter(a0, b0, c0, d0, o, x);
  stokes_quarter(a1, b1, c1, d1, o, x + 4);
}
// 16 pixels from x; adds the valid pixels' redundancy squares to rho2 and returns their count.
inline int stokes_lanes(const PolarRow& r, int x, const StokesParams& p, const RowOut& o, cv::v_int32x4& rho2) {
  using namespace cv;
  v_uint8x16 a, b, c, d;
  if (r.stride == 1) {
    a = v_load(r.a0 + x), b = v_load(r.a45 + x), c = v_load(r.a90 + x), d = v_load(r.a135 + x);
  } else {
    v_load_deinterleave(r.a90 + 2 * x, c, b);
    v_load_deinterleave(r.a135 + 2 * x, d, a);
  }
  const v_uint8x16 lo = v_min(v_min(a, b), v_min(c, d)), hi = v_max(v_max(a, b), v_max(c, d));
  const v_uint8x16 ok = (lo > v_setall_u8(uchar(p.min_level))) & (hi < v_setall_u8(uchar(p.max_level)));
  v_store(o.V + x, ok);
  v_uint16x8 a0, a1, b0, b1, c0, c1, d0, d1;
  v_int16x8 ok0, ok1;
  v_expand(a, a0, a1), v_expand(b, b0, b1), v_expand(c, c0, c1), v_expand(d, d0, d1);
  v_expand(v_reinterpret_as_s8(ok), ok0, ok1);
  // (8- and 16-bit + and − saturate: the sums fit, and the difference is taken signed.)
  const v_int16x8 rho0 = (v_reinterpret_as_s16(a0 + c0) - v_reinterpret_as_s16(b0 + d0)) & ok0;
  const v_int16x8 rho1 = (v_reinterpret_as_s16(a1 + c1) - v_reinterpret_as_s16(b1 + d1)) & ok1;
  rho2 += v_dotprod(rho0, rho0) + v_dotprod(rho1, rho1);
  stokes_eighth(a0, b0, c0, d0, o, x);
  stokes_eighth(a1, b1, c1, d1, o, x + 8);
  return __builtin_popcount(unsigned(v_signmask(ok)));
}
#endif

// One row; returns the number of valid pixels and adds their redundancy squares to rho2.
long stokes_row(const PolarRow& r, int width, const StokesParams& p, const RowOut& o, double& rho2) {
  long n = 0;
  int x = 0;
#if CV_SIMD128
  // Each lane gains at most 4 · 510² per step: flushed every 1024 steps, far below 2³¹.
  while (x + 16 <= width) {
    cv::v_int32x4 acc = cv::v_setzero_s32();
    for (int k = 0; k < 1024 && x + 16 <= width; ++k, x += 16) n += stokes_lanes(r, x, p, o, acc);
    rho2 += double(cv::v_reduce_sum(acc));
  }
#endif
  long long tail = 0;
  for (const int s = r.stride; x < width; ++x) {
    tail += stokes_pixel(r.a0[s * x], r.a45[s * x], r.a90[s * x], r.a135[s * x], p, o, x);
    n += o.V[x] ? 1 : 0;
  }
  rho2 += double(tail);
  return n;
}

template <class RowAt>
StokesImage analyse(cv::Size sz, RowAt row_at, const StokesParams& p) {
  StokesImage s;
  s.I.create(sz, CV_32F);
  s.Q.create(sz, CV_32F);
  s.U.create(sz, CV_32F);
  s.aop_rad.create(sz, CV_32F);
  s.dop.create(sz, CV_32F);
  s.valid.create(sz, CV_8U);
  double rho2 = 0;  // Σ ((I0 + I90) − (I45 + I135))² over the valid pixels: 4σ² each, σ² = σ_Q²/2
  long n_valid = 0;
  for (int y = 0; y < sz.height; ++y) {
    const RowOut o{s.I.ptr<float>(y), s.Q.ptr<float>(y), s.U.ptr<float>(y), s.dop.ptr<float>(y),
                   s.valid.ptr<uint8_t>(y)};
    n_valid += stokes_row(row_at(y), sz.width, p, o, rho2);
  }
  // AoP = ½·atan2(U, Q), in (−π/2, π/2]: cv::phase gives atan2 in [0, 2π).
  cv::phase(s.Q, s.U, s.aop_rad);
  for (int y = 0; y < sz.height; ++y) {
    float* A = s.aop_rad.ptr<float>(y);
    for (int x = 0; x < sz.width; ++x) {
      const float half = 0.5f * A[x];
      A[x] = half > float(kPi / 2) ? half - float(kPi) : half;
    }
  }
  s.qu_noise = n_valid > 0 ? std::sqrt(0.5 * rho2 / double(n_valid)) : 0.0;
  return s;
}
void check(const cv::Mat& m, const char* name, cv::Size size) {
  if (m.empty()) throw Error(std::string("Stokes: the ") + name + " image is empty");
  if (m.type() != CV_8UC1) throw Error(std::string("Stokes: the ") + name + " image must be 8-bit grey");
  if (m.size() != size) throw Error(std::string("Stokes: the ") + name + " image has another size than the 0° image");
}
}  // namespace

StokesImage stokes_from_four(const cv::Mat& i0, const cv::Mat& i45, const cv::Mat& i90, const cv::Mat& i135,
                             const StokesParams& p) {
  p.validate();
  check(i0, "0°", i0.size());
  check(i45, "45°", i0.size());
  check(i90, "90°", i0.size());
  check(i135, "135°", i0.size());
  return analyse(
      i0.size(),
      [&](int y) {
        return PolarRow{i0.ptr<uint8_t>(y), i45.ptr<uint8_t>(y), i90.ptr<uint8_t>(y), i135.ptr<uint8_t>(y), 1};
      },
      p);
}

StokesImage stokes_from_mosaic(const cv::Mat& m, const StokesParams& p) {
  p.validate();
  if (m.empty() || m.type() != CV_8UC1) throw Error("Stokes: the mosaic must be a non-empty 8-bit grey image");
  if (m.cols < 2 || m.rows < 2) throw Error("Stokes: the mosaic needs at least one 2x2 super-pixel");
  const cv::Size half(m.cols / 2, m.rows / 2);
  // Read in place (IMX250MZR: row 0 = 90°, 45°; row 1 = 135°, 0°): each polarizer image is every
  // other pixel of every other row.
  StokesImage s = analyse(
      half,
      [&](int y) {
        const uint8_t *r0 = m.ptr<uint8_t>(2 * y), *r1 = m.ptr<uint8_t>(2 * y + 1);
        return PolarRow{r1 + 1, r0 + 1, r0, r1, 2};
      },
      p);
  s.pixel_pitch = 2;
  return s;
}

}  // namespace horizon
