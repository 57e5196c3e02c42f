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
// atan2 with a minimax polynomial for atan on [0, 1] (its error bound is 1e-5 rad, far below the
// AoP noise), cheaper than std::atan2; this runs on every pixel of every sky frame.
inline float fast_atan2(float y, float x) {
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  if (mx == 0.f) return 0.f;
  const float t = mn / mx, t2 = t * t;
  float r = t * (0.9998660f + t2 * (-0.3302995f + t2 * (0.1801410f + t2 * (-0.0851330f + t2 * 0.0208351f))));
  if (ay > ax) r = float(kPi / 2) - r;
  if (x < 0) r = float(kPi) - r;
  return y < 0 ? -r : r;
}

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
  for (int y = 0; y < sz.height; ++y) {
    const uint8_t *a = i0.ptr<uint8_t>(y), *b = i45.ptr<uint8_t>(y), *c = i90.ptr<uint8_t>(y),
                  *d = i135.ptr<uint8_t>(y);
    float *I = s.I.ptr<float>(y), *Q = s.Q.ptr<float>(y), *U = s.U.ptr<float>(y), *A = s.aop_rad.ptr<float>(y),
          *P = s.dop.ptr<float>(y);
    uint8_t* V = s.valid.ptr<uint8_t>(y);
    for (int x = 0; x < sz.width; ++x) {
      const int lo = std::min(std::min(a[x], b[x]), std::min(c[x], d[x]));
      const int hi = std::max(std::max(a[x], b[x]), std::max(c[x], d[x]));
      const float i = 0.5f * float(a[x] + b[x] + c[x] + d[x]);  // I = (I0 + I45 + I90 + I135)/2
      const float q = float(a[x]) - float(c[x]);                // Q = I0 − I90
      const float u = float(b[x]) - float(d[x]);                // U = I45 − I135
      I[x] = i;
      Q[x] = q;
      U[x] = u;
      A[x] = 0.5f * fast_atan2(u, q);                     // AoP = ½·atan2(U, Q)
      P[x] = i > 0 ? std::sqrt(q * q + u * u) / i : 0.f;  // DoP = √(Q² + U²)/I
      V[x] = (lo > p.min_level && hi < p.max_level) ? 255 : 0;
    }
  }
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
