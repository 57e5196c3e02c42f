#include "refine/haze_horizon.hpp"

#include <algorithm>
#include <cmath>

namespace horizon::refine {

void HazeHorizonParams::validate() const {
  auto fail = [](const char* m) { throw Error(std::string("haze horizon parameters: ") + m); };
  if (!(sky_fraction > 0 && sky_fraction < 1)) fail("sky_fraction must be in (0, 1)");
  if (!(ground_fraction > 0 && ground_fraction < 1)) fail("ground_fraction must be in (0, 1)");
  if (!(max_shift_fraction > 0 && max_shift_fraction < 0.5)) fail("max_shift_fraction must be in (0, 0.5)");
  if (!(min_kappa_px >= 0)) fail("min_kappa_px must be >= 0");
  if (!(min_r2 >= 0 && min_r2 <= 1)) fail("min_r2 must be in [0, 1]");
}

namespace {

// The mean grey level at signed distances d = (k − n_sky)·step, k = 0 … n_sky + n_ground, from
// the line (positive into the ground), averaged over 64 places along the line inside the frame
// (nearest-pixel samples): profile[k], −1 where too few samples fell inside the frame.
void mean_profile(const cv::Mat& g, const Line& line, int n_sky, int n_ground, double step, HazeHorizonWorkspace& ws) {
  const size_t n = size_t(n_sky + n_ground + 1);
  ws.sum.assign(n, 0.0);
  ws.count.assign(n, 0.0);
  cv::Point2d p1, p2;
  if (!clip_to_image(line, g.size(), p1, p2)) return;
  const cv::Point2d down(-line.a, -line.b);  // into the ground
  constexpr int kAlong = 64;
  for (int i = 0; i < kAlong; ++i) {
    const cv::Point2d q = p1 + (p2 - p1) * ((i + 0.5) / kAlong);
    for (size_t k = 0; k < n; ++k) {
      const cv::Point2d r = q + down * ((double(k) - n_sky) * step);
      const int x = int(std::lround(r.x)), y = int(std::lround(r.y));
      if (x < 0 || y < 0 || x >= g.cols || y >= g.rows) continue;
      ws.sum[k] += g.ptr<uint8_t>(y)[x];
      ws.count[k] += 1.0;
    }
  }
  ws.profile.assign(n, -1.0);
  for (size_t k = 0; k < n; ++k)
    if (ws.count[k] >= 8) ws.profile[k] = ws.sum[k] / ws.count[k];
}

struct Fit {
  double sse = 1e300, s0 = 0, kappa = 0;
};

double det3(const double m[3][3]) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// Running sums over the samples k < K of the sky side's terms (1, k, k², y, y·k), K = 0 … n:
// prefix[5K + t]. The sky side of s0 = i has u_c = i − k, so its sums follow from these.
void sky_prefix(const std::vector<double>& prof, std::vector<double>& prefix) {
  prefix.assign(5 * (prof.size() + 1), 0.0);
  for (size_t k = 0; k < prof.size(); ++k) {
    const double y = prof[k] >= 0 ? prof[k] : 0.0, w = prof[k] >= 0 ? 1.0 : 0.0, kk = double(k);
    const double add[5] = {w, w * kk, w * kk * kk, y, y * kk};
    for (int t = 0; t < 5; ++t) prefix[5 * (k + 1) + t] = prefix[5 * k + t] + add[t];
  }
}

// Least squares of a + b·exp(−κ/(s − s0)) (s > s0) and a + c·(s0 − s) (s ≤ s0) for one (s0, κ),
// s and s0 in samples (s0 = sample i), exp_k[j] = exp(−κ/j): the 3 × 3 normal equations in
// (a, b, c), whose b–c term is 0 (no sample has both), solved by Cramer's rule; returns the SSE.
double fit_sse(const std::vector<double>& prof, int i, const std::vector<double>& exp_k,
               const std::vector<double>& prefix, double yy) {
  const size_t K = size_t(std::clamp(i + 1, 0, int(prof.size())));  // samples k ≤ i: the sky side
  const double* P = &prefix[5 * K];
  const double n_s = P[0], sk = P[1], skk = P[2], sy = P[3], syk = P[4];
  // Sky: u_c = i − k: Σu_c = i·n − Σk, Σu_c² = i²n − 2iΣk + Σk², Σy·u_c = iΣy − Σyk.
  const double c1 = i * n_s - sk, c2 = double(i) * i * n_s - 2.0 * i * sk + skk, cy = i * sy - syk;
  double n_g = 0, e1 = 0, e2 = 0, gy = 0, ey = 0;
  for (size_t k = K; k < prof.size(); ++k) {
    if (prof[k] < 0) continue;
    const double e = exp_k[k - size_t(i)];
    n_g += 1;
    e1 += e;
    e2 += e * e;
    gy += prof[k];
    ey += e * prof[k];
  }
  const double S[3][3] = {{n_s + n_g, e1, c1}, {e1, e2, 0}, {c1, 0, c2}};
  const double r[3] = {sy + gy, ey, cy};
  const double D = det3(S);
  if (std::fabs(D) < 1e-9) return 1e300;
  double beta[3];
  for (int c = 0; c < 3; ++c) {
    double M[3][3];
    for (int a = 0; a < 3; ++a)
      for (int m = 0; m < 3; ++m) M[a][m] = m == c ? r[a] : S[a][m];
    beta[c] = det3(M) / D;
  }
  double sse = yy;  // yᵀy − 2βᵀr + βᵀSβ
  for (int a = 0; a < 3; ++a) {
    sse -= 2 * beta[a] * r[a];
    for (int m = 0; m < 3; ++m) sse += beta[a] * S[a][m] * beta[m];
  }
  return std::max(sse, 0.0);
}

// The 1σ of the horizon's place, in samples: half the run of offsets around the best whose SSE
// (minimised over κ) stays within one residual variance of the best's (Δχ² = 1), the variance
// SSE / (n − 5) for the five parameters (s0, κ, a, b, c).
double place_sigma(const std::vector<double>& sse_at, double best_sse, double n) {
  const double limit = best_sse + best_sse / std::max(1.0, n - 5.0);
  size_t lo = sse_at.size(), hi = 0;
  for (size_t i = 0; i < sse_at.size(); ++i)
    if (sse_at[i] <= limit) {
      lo = std::min(lo, i);
      hi = std::max(hi, i);
    }
  return lo > hi ? 0.0 : 0.5 * double(hi - lo + 1);
}

}  // namespace

HazeHorizonResult place_in_haze(const cv::Mat& g, Line& line, const HazeHorizonParams& p, HazeHorizonWorkspace& ws,
                                bool both_ways) {
  HazeHorizonResult out;
  if (!p.enabled || g.empty() || !line.valid()) return out;
  // At most ~120 samples across the profile, whatever the frame's size.
  const double step = std::max(1.0, (p.sky_fraction + p.ground_fraction) * g.rows / 120.0);
  const int n_sky = std::max(4, int(p.sky_fraction * g.rows / step));
  const int n_ground = std::max(8, int(p.ground_fraction * g.rows / step));
  mean_profile(g, line, n_sky, n_ground, step, ws);
  double mean = 0, n = 0;
  for (double v : ws.profile)
    if (v >= 0) {
      mean += v;
      n += 1;
    }
  if (n < 16) return out;
  mean /= n;
  double sst = 0, yy = 0;
  for (double v : ws.profile)
    if (v >= 0) {
      sst += (v - mean) * (v - mean);
      yy += v * v;
    }
  if (sst <= 1e-9) return out;
  sky_prefix(ws.profile, ws.prefix);
  Fit best;
  const int max_shift = int(p.max_shift_fraction * g.rows / step);
  const int max_down = both_ways ? max_shift : 2;
  ws.exp_k.resize(ws.profile.size() + size_t(max_shift) + 4);
  ws.sse_at.assign(size_t(max_shift + max_down + 1), 1e300);  // the best over κ, per s0
  for (double kappa = 0.25; kappa <= 0.6 * n_ground; kappa *= 1.3) {
    ws.exp_k[0] = 0.0;
    for (size_t j = 1; j < ws.exp_k.size(); ++j) ws.exp_k[j] = std::exp(-kappa / double(j));
    for (int s0 = -max_shift; s0 <= max_down; ++s0) {
      const double sse = fit_sse(ws.profile, n_sky + s0, ws.exp_k, ws.prefix, yy);
      double& at = ws.sse_at[size_t(s0 + max_shift)];
      at = std::min(at, sse);
      if (sse < best.sse) best = {sse, double(s0), kappa};
    }
  }
  out.sigma_px = place_sigma(ws.sse_at, best.sse, n) * step;
  out.kappa_px = best.kappa * step;
  out.r2 = 1.0 - best.sse / sst;
  if (out.kappa_px < p.min_kappa_px || out.r2 < p.min_r2 || (both_ways ? best.s0 == 0 : best.s0 >= 0)) return out;
  out.moved = true;
  out.shift_px = -best.s0 * step;
  line.c -= out.shift_px;  // toward the sky: the points p + shift·n are the new line
  return out;
}

}  // namespace horizon::refine
