// Stokes analysis of a sky camera behind polarizers (seed 001, Section 3).
#include "horizon/angles.hpp"
#include "horizon/polar.hpp"

#include <cmath>

namespace horizon {

void StokesParams::validate() const {
  if (min_level < 0 || max_level > 255 || min_level >= max_level)
    throw Error("Stokes: need 0 <= min_level < max_level <= 255");
}

namespace {
StokesImage analyse(const cv::Mat& i0, const cv::Mat& i45, const cv::Mat& i90, const cv::Mat& i135,
                    const StokesParams& p) {
  StokesImage s;
  const cv::Size sz = i0.size();
  s.I.create(sz, CV_32F);
  s.Q.create(sz, CV_32F);
  s.U.create(sz, CV_32F);
  s.aop_rad.create(sz, CV_32F);
  s.dop.create(sz, CV_32F);
  s.valid.create(sz, CV_8U);
  double rho2 = 0;  // Σ ((I0 + I90) − (I45 + I135))² over the valid pixels: 4σ² each, σ² = σ_Q²/2
  long n_valid = 0;
  for (int y = 0; y < sz.height; ++y) {
    const uint8_t *a = i0.ptr<uint8_t>(y), *b = i45.ptr<uint8_t>(y), *c = i90.ptr<uint8_t>(y),
                  *d = i135.ptr<uint8_t>(y);
    float *I = s.I.ptr<float>(y), *Q = s.Q.ptr<float>(y), *U = s.U.ptr<float>(y), *P = s.dop.ptr<float>(y);
    uint8_t* V = s.valid.ptr<uint8_t>(y);
    long long rho2_row = 0;
    for (int x = 0; x < sz.width; ++x) {
      const int lo = std::min(std::min(a[x], b[x]), std::min(c[x], d[x]));
      const int hi = std::max(std::max(a[x], b[x]), std::max(c[x], d[x]));
      const float i = 0.5f * float(a[x] + b[x] + c[x] + d[x]);  // I = (I0 + I45 + I90 + I135)/2
      const float q = float(a[x]) - float(c[x]);                // Q = I0 − I90
      const float u = float(b[x]) - float(d[x]);                // U = I45 − I135
      I[x] = i;
      Q[x] = q;
      U[x] = u;
      P[x] = i > 0 ? std::sqrt(q * q + u * u) / i : 0.f;  // DoP = √(Q² + U²)/I
      V[x] = (lo > p.min_level && hi < p.max_level) ? 255 : 0;
      const int rho = (a[x] + c[x]) - (b[x] + d[x]), ok = V[x] ? 1 : 0;
      rho2_row += ok * rho * rho;
      n_valid += ok;
    }
    rho2 += double(rho2_row);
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
  return analyse(i0, i45, i90, i135, p);
}

StokesImage stokes_from_mosaic(const cv::Mat& m, const StokesParams& p) {
  p.validate();
  if (m.empty() || m.type() != CV_8UC1) throw Error("Stokes: the mosaic must be a non-empty 8-bit grey image");
  if (m.cols < 2 || m.rows < 2) throw Error("Stokes: the mosaic needs at least one 2x2 super-pixel");
  const cv::Size half(m.cols / 2, m.rows / 2);
  // De-interleave (IMX250MZR: row 0 = 90°, 45°; row 1 = 135°, 0°) with strided views, no copies
  // per pixel: each polarizer image is every other pixel of every other row.
  cv::Mat i0(half, CV_8U), i45(half, CV_8U), i90(half, CV_8U), i135(half, CV_8U);
  for (int y = 0; y < half.height; ++y) {
    const uint8_t* r0 = m.ptr<uint8_t>(2 * y);
    const uint8_t* r1 = m.ptr<uint8_t>(2 * y + 1);
    uint8_t *a90 = i90.ptr<uint8_t>(y), *a45 = i45.ptr<uint8_t>(y), *a135 = i135.ptr<uint8_t>(y),
            *a0 = i0.ptr<uint8_t>(y);
    for (int x = 0; x < half.width; ++x) {
      a90[x] = r0[2 * x];
      a45[x] = r0[2 * x + 1];
      a135[x] = r1[2 * x];
      a0[x] = r1[2 * x + 1];
    }
  }
  StokesImage s = analyse(i0, i45, i90, i135, p);
  s.pixel_pitch = 2;
  return s;
}

}  // namespace horizon
