#include "refine/haze_horizon.hpp"

#include "horizon/angles.hpp"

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
  if (!(knee_reach_fraction >= 0 && knee_reach_fraction < 0.5)) fail("knee_reach_fraction must be in [0, 0.5)");
  if (!(max_turn_deg >= 0 && max_turn_deg <= 45)) fail("max_turn_deg must be in [0, 45]");
  if (!(knee_band_kappa > 0 && knee_band_kappa <= 10)) fail("knee_band_kappa must be in (0, 10]");
  if (!(max_kappa_fraction > 0 && max_kappa_fraction <= 10)) fail("max_kappa_fraction must be in (0, 10]");
  if (!(ridge_reach_fraction >= 0 && ridge_reach_fraction < 1)) fail("ridge_reach_fraction must be in [0, 1)");
  if (!(ridge_drop > 0)) fail("ridge_drop must be > 0");
  if (!(ridge_spread_ratio > 0)) fail("ridge_spread_ratio must be > 0");
  if (!(ridge_max_kappa_fraction > 0 && ridge_max_kappa_fraction <= 10))
    fail("ridge_max_kappa_fraction must be in (0, 10]");
  if (!(max_sky_below >= 0 && max_sky_below <= 1)) fail("max_sky_below must be in [0, 1]");
  if (!(max_rise_below >= 0)) fail("max_rise_below must be >= 0");
}

namespace {

constexpr int kMaxAlong = 64;  // places along the line per profile sample, at most

// The mean grey level at signed distances d = (k − n_sky)·step, k = 0 … n_sky + n_ground, from
// the chord p1–p2 of the line (positive into the ground, `down`), averaged over `n_along`
// places along it inside the frame (nearest-pixel samples): profile[k], −1 where fewer than
// n_along / 8 samples fell inside the frame. With kCountAbove, ws.above[k]: how many of them are at
// least `level`.
template <bool kCountAbove = false>
void mean_profile(const cv::Mat& g, cv::Point2d p1, cv::Point2d p2, cv::Point2d down, int n_along, int n_sky,
                  int n_ground, double step, HazeHorizonWorkspace& ws, int level = 256) {
  const size_t n = size_t(n_sky + n_ground + 1);
  ws.sum.assign(n, 0.0);
  if constexpr (kCountAbove) ws.above.assign(n, 0.0);
  ws.count.assign(n, 0.0);
  ws.sumsq.assign(n, 0.0);
  ws.profile.assign(n, -1.0);
  const double x_end = g.cols - 0.5, y_end = g.rows - 0.5;
  n_along = std::min(n_along, kMaxAlong);
  const cv::Point2d along = (p2 - p1) * (1.0 / n_along);
  double base_x[kMaxAlong], base_y[kMaxAlong];  // the places along the chord
  for (int i = 0; i < n_along; ++i) {
    const double t = i + 0.5;
    base_x[i] = p1.x + along.x * t;
    base_y[i] = p1.y + along.y * t;
  }
  for (size_t k = 0; k < n; ++k) {
    const double d = (double(k) - n_sky) * step, dx = down.x * d, dy = down.y * d;
    int sum = 0, sumsq = 0, count = 0, above = 0;  // exact: at most kMaxAlong × 255²
    for (int i = 0; i < n_along; ++i) {
      const double rx = base_x[i] + dx, ry = base_y[i] + dy;
      // Nearest pixel (halves away from zero), inside the frame: rx rounds into [0, cols).
      if (!(rx > -0.5 && ry > -0.5 && rx < x_end && ry < y_end)) continue;
      const int v = g.ptr<uint8_t>(int(ry + 0.5))[int(rx + 0.5)];
      sum += v;
      sumsq += v * v;
      ++count;
      if constexpr (kCountAbove) above += int(v >= level);
    }
    ws.sum[k] = sum;
    if constexpr (kCountAbove) ws.above[k] = above;
    ws.sumsq[k] = sumsq;
    ws.count[k] = count;
    if (count >= n_along / 8) ws.profile[k] = double(sum) / count;
  }
}

struct Fit {
  double sse = 1e300, s0 = 0, kappa = 0;
};

double det3(const double m[3][3]) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// Running sums over the samples k < K of the sky side's terms (1, k, k², y, y·k), K = 0 … n:
// prefix[5K + t]. The sky side of s0 = i has u_c = i − k, so its sums follow from these. Also each
// sample's weight (1 where valid) and level (0 where not), for the ground side's loop.
void sky_prefix(HazeHorizonWorkspace& ws) {
  const std::vector<double>& prof = ws.profile;
  ws.prefix.assign(5 * (prof.size() + 1), 0.0);
  ws.weight.resize(prof.size());
  ws.level.resize(prof.size());
  for (size_t k = 0; k < prof.size(); ++k) {
    const double y = prof[k] >= 0 ? prof[k] : 0.0, w = prof[k] >= 0 ? 1.0 : 0.0, kk = double(k);
    ws.weight[k] = w;
    ws.level[k] = y;
    const double add[5] = {w, w * kk, w * kk * kk, y, y * kk};
    for (int t = 0; t < 5; ++t) ws.prefix[5 * (k + 1) + t] = ws.prefix[5 * k + t] + add[t];
  }
}

// The ground side's sums Σw·e, Σw·e², Σy·e over samples k = K … n − 1, e = exp_k[k − i]: four
// accumulators each, so that the additions do not wait on one another.
void ground_sums(const HazeHorizonWorkspace& ws, size_t K, int i, double& e1, double& e2, double& ey) {
  e1 = e2 = ey = 0;
  if (K >= ws.profile.size()) return;
  const size_t m = ws.profile.size() - K;  // samples on the ground side
  const double *W = ws.weight.data() + K, *Y = ws.level.data() + K;
  const double* E = ws.exp_k.data() + (ptrdiff_t(K) - i);  // E[j] = exp_k[K + j − i]
  double a[4] = {0, 0, 0, 0}, b[4] = {0, 0, 0, 0}, c[4] = {0, 0, 0, 0};
  size_t j = 0;
  for (; j + 4 <= m; j += 4)
    for (size_t t = 0; t < 4; ++t) {
      const double e = E[j + t], we = W[j + t] * e;
      a[t] += we;
      b[t] += we * e;
      c[t] += Y[j + t] * e;
    }
  for (; j < m; ++j) {
    const double e = E[j], we = W[j] * e;
    a[0] += we;
    b[0] += we * e;
    c[0] += Y[j] * e;
  }
  e1 = (a[0] + a[1]) + (a[2] + a[3]);
  e2 = (b[0] + b[1]) + (b[2] + b[3]);
  ey = (c[0] + c[1]) + (c[2] + c[3]);
}

// Least squares of a + b·exp(−κ/(s − s0)) (s > s0) and a + c·(s0 − s) (s ≤ s0) for one (s0, κ),
// s and s0 in samples (s0 = sample i), on ws.profile with sky_prefix's sums and
// ws.exp_k[j] = exp(−κ/j): the 3 × 3 normal equations in (a, b, c), whose b–c term is 0 (no
// sample has both), solved by Cramer's rule; returns the SSE.
double fit_sse(const HazeHorizonWorkspace& ws, int i, double yy) {
  const size_t n = ws.profile.size();
  const size_t K = size_t(std::clamp(i + 1, 0, int(n)));  // samples k ≤ i: the sky side
  const double* P = &ws.prefix[5 * K];
  const double* T = &ws.prefix[5 * n];  // every sample's sums
  const double n_s = P[0], sk = P[1], skk = P[2], sy = P[3], syk = P[4];
  // Sky: u_c = i − k: Σu_c = i·n − Σk, Σu_c² = i²n − 2iΣk + Σk², Σy·u_c = iΣy − Σyk.
  const double c1 = i * n_s - sk, c2 = double(i) * i * n_s - 2.0 * i * sk + skk, cy = i * sy - syk;
  const double n_g = T[0] - n_s, gy = T[3] - sy;
  double e1, e2, ey;
  ground_sums(ws, K, i, e1, e2, ey);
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

// The profile's valid samples: their count n, their spread about the mean (SST) and yᵀy; false
// when too few are valid or the profile is flat.
struct ProfileStats {
  double n = 0, sst = 0, yy = 0;
};
bool profile_stats(const std::vector<double>& prof, ProfileStats& st) {
  double mean = 0;
  for (double v : prof)
    if (v >= 0) {
      mean += v;
      st.n += 1;
    }
  if (st.n < 16) return false;
  mean /= st.n;
  for (double v : prof)
    if (v >= 0) {
      st.sst += (v - mean) * (v - mean);
      st.yy += v * v;
    }
  return st.sst > 1e-9;
}

// ws.exp_k[j] = exp(−κ/j), j = 0 … n_exp − 1 (0 at j = 0), kept where it already holds that κ
// and size (the knee search keeps one κ).
void exp_table(HazeHorizonWorkspace& ws, double kappa, size_t n_exp) {
  if (ws.exp_k.size() == n_exp && ws.exp_kappa == kappa) return;
  ws.exp_k.resize(n_exp);
  ws.exp_k[0] = 0.0;
  for (size_t j = 1; j < n_exp; ++j) ws.exp_k[j] = std::exp(-kappa / double(j));
  ws.exp_kappa = kappa;
}

// The grid search over the horizon's offset s0 ∈ [−up, down] samples from the line and κ from
// kappa_lo up to kappa_hi by factors of 1.3 (one κ when they are equal), every `stride`-th
// offset, on the profile in ws.profile with its prefix sums: the best fit, and the best SSE over
// κ per offset in ws.sse_at.
Fit search_offsets(HazeHorizonWorkspace& ws, int n_sky, int up, int down, double kappa_lo, double kappa_hi, double yy,
                   int stride = 1) {
  Fit best;
  const size_t n_exp = ws.profile.size() + size_t(std::max(up, 0)) + 4;
  ws.sse_at.assign(size_t(up + down + 1), 1e300);
  for (double kappa = kappa_lo; kappa <= kappa_hi; kappa *= 1.3) {
    exp_table(ws, kappa, n_exp);
    for (int s0 = -up; s0 <= down; s0 += stride) {
      const double sse = fit_sse(ws, n_sky + s0, yy);
      double& at = ws.sse_at[size_t(s0 + up)];
      at = std::min(at, sse);
      if (sse < best.sse) best = {sse, double(s0), kappa};
    }
  }
  return best;
}

// The samples across the line: step (pixels), and how many into the sky and into the ground.
struct ProfileGrid {
  double step = 1;
  int n_sky = 0, n_ground = 0;
};

// The line turned by `angle_rad` about its chord's middle and moved `s0_px` into the ground.
Line turned(const cv::Mat& g, const Line& line, double angle_rad, double s0_px) {
  cv::Point2d q1, q2;
  if (!clip_to_image(line, g.size(), q1, q2)) return line;
  const cv::Point2d mid = 0.5 * (q1 + q2), sky(line.a, line.b);
  Line l = Line::from_angle_point(std::atan2(line.a, -line.b) + angle_rad, mid).oriented_toward(mid + sky * 10.0);
  l.c += s0_px;
  return l;
}

// A turn of the line: the least residual per pixel found for it, its angle, and its place.
struct Turn {
  double mse = 1e300, angle_rad = 0, s0 = 0;
};
constexpr int kTurnAlong = 32;  // places along the line per turn: the spread needs fewer than the place

// The line turned about its chord's middle by each angle in ±max_deg (steps of step_deg) from
// the centre's angle, no further than ±limit_rad from the line, each turn's mean profile fitted
// with κ given for the horizon's place from lo to hi samples (negative: toward the sky): the
// turn and place with the least residual over every pixel sampled, that is the pixels' spread
// about their sample's mean plus the mean profile's misfit (weighted by the mean count per
// sample). At the wrong angle a sample mixes pixels from different depths, so the spread grows,
// and the knee at the horizon blurs.
Turn best_turn(const cv::Mat& g, const Line& line, const ProfileGrid& pg, double kappa, int lo, int hi,
               const Turn& centre, double max_deg, double step_deg, double limit_rad, int stride,
               HazeHorizonWorkspace& ws) {
  Turn best = centre;  // the centre's fit, from the coarser search, is not computed again
  for (double d = -max_deg; d <= max_deg + 1e-9; d += step_deg) {
    const double th = centre.angle_rad + deg_to_rad(d);
    if (std::fabs(th) > limit_rad + 1e-9 || (centre.mse < 1e300 && std::fabs(d) < 1e-9)) continue;
    const Line l = turned(g, line, th, 0.0);
    cv::Point2d q1, q2;
    if (!clip_to_image(l, g.size(), q1, q2)) continue;
    mean_profile(g, q1, q2, cv::Point2d(-l.a, -l.b), kTurnAlong, pg.n_sky, pg.n_ground, pg.step, ws);
    ProfileStats ps;
    if (!profile_stats(ws.profile, ps)) continue;
    sky_prefix(ws);
    const Fit f = search_offsets(ws, pg.n_sky, -lo, hi, kappa, kappa, ps.yy, stride);
    double spread = 0, pixels = 0;
    for (size_t k = 0; k < ws.profile.size(); ++k)
      if (ws.profile[k] >= 0) {
        spread += ws.sumsq[k] - ws.sum[k] * ws.sum[k] / ws.count[k];
        pixels += ws.count[k];
      }
    const double mse = (spread + f.sse * pixels / ps.n) / pixels;
    if (mse < best.mse) best = {mse, th, f.s0};
  }
  return best;
}

// The knee in the plane: the horizon's angle and place found together, searched over turns
// within ±max_turn_deg in steps of 2°, then by 0.5° and 0.25° around the best, and places from
// knee_reach_fraction × height toward the sky to half the profile's sky run toward the ground,
// κ kept from the placing fit, the profile's ground side cut at knee_band_kappa·κ below the
// placed line. The line moves to the best.
void find_knee(const cv::Mat& g, Line& line, const ProfileGrid& pg, double kappa, const HazeHorizonParams& p,
               HazeHorizonWorkspace& ws, HazeHorizonResult& out) {
  ProfileGrid knee = pg;
  const int up = int(p.knee_reach_fraction * g.rows / pg.step), down = pg.n_sky / 2;
  knee.n_sky += up;  // every place searched keeps the sky run beyond it
  // Only the haze's band: beyond it the ground's own texture (field edges, a sea's streaks)
  // would set the turn.
  // A κ beyond the usual range (on the ridge) would take the band deep into the ground's texture.
  const double band_kappa = std::min(kappa, p.max_kappa_fraction * pg.n_ground);
  knee.n_ground = std::clamp(int(p.knee_band_kappa * band_kappa) + 2, 8, pg.n_ground);
  const double limit = deg_to_rad(p.max_turn_deg);
  // A turn about the chord's middle hardly moves the place there: the finer turns search places
  // near the coarse best only.
  const auto near = [&](const Turn& t) {
    return std::pair(std::max(-up, int(t.s0) - 4), std::min(down, int(t.s0) + 4));
  };
  const Turn coarse = best_turn(g, line, knee, kappa, -up, down, Turn{}, p.max_turn_deg, 2.0, limit, 2, ws);
  const auto [lo1, hi1] = near(coarse);
  const Turn mid = best_turn(g, line, knee, kappa, lo1, hi1, coarse, 1.0, 0.5, limit, 1, ws);
  const auto [lo2, hi2] = near(mid);
  const Turn fine = best_turn(g, line, knee, kappa, lo2, hi2, mid, 0.25, 0.25, limit, 1, ws);
  if (!(fine.mse < 1e300)) return;
  line = turned(g, line, fine.angle_rad, fine.s0 * pg.step);
  out.shift_px -= fine.s0 * pg.step;
  out.turn_deg = rad_to_deg(fine.angle_rad);
}

// The spread of sample k's pixels along the line (their standard deviation), 0 for fewer than 2.
double sample_spread(const HazeHorizonWorkspace& ws, size_t k) {
  if (ws.count[k] < 2) return 0.0;
  const double mean = ws.sum[k] / ws.count[k];
  return std::sqrt(std::max(0.0, ws.sumsq[k] / ws.count[k] - mean * mean));
}

double median_of(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The first ridge of the mean profile toward the sky, n_up samples above the line in ws.profile
// (sample n_up − j lies j samples up): the highest level, each sample smoothed over ±2, before
// the level falls ridge_drop below it; −1 where it never falls within the profile.
int first_ridge(const HazeHorizonWorkspace& ws, int n_up, double drop) {
  double top = -1;
  int at = 0;
  for (int j = 0; j <= n_up; ++j) {
    const int k = n_up - j;
    double v = 0;
    int c = 0;
    for (int i = std::max(0, k - 2); i <= std::min(n_up, k + 2); ++i)
      if (ws.profile[size_t(i)] >= 0) {
        v += ws.profile[size_t(i)];
        ++c;
      }
    if (c == 0) return -1;  // the frame's edge
    v /= c;
    if (v > top) {
      top = v;
      at = j;
    } else if (v < top - drop) {
      return at;
    }
  }
  return -1;
}

// Thick haze fades the ground into the horizon's air-light, the brightest level along the normal
// in daylight (the sky darkens upward, the ground downward), and the sky mask may take in the
// fogged band, so that the line lies far under the horizon. Returns how many samples above the
// line that ridge lies (0: the line lies at it, or above it in the sky, where the level falls at
// once), −1 where there is none or the band climbed is not haze: haze is uniform along the line,
// so its spread there stays within ridge_spread_ratio × the sky's above the ridge (+1 grey level
// for quantisation); clutter or clouds climbed through are not.
int ridge_above(const cv::Mat& g, const Line& line, double step, const HazeHorizonParams& p, HazeHorizonWorkspace& ws) {
  cv::Point2d p1, p2;
  if (!clip_to_image(line, g.size(), p1, p2)) return -1;
  const int n_up = int(p.ridge_reach_fraction * g.rows / step);
  mean_profile(g, p1, p2, cv::Point2d(-line.a, -line.b), 64, n_up, 0, step, ws);
  const int at = first_ridge(ws, n_up, p.ridge_drop);
  if (at < 0) return -1;
  double band_max = 0;
  for (int j = 0; j < at; ++j) band_max = std::max(band_max, sample_spread(ws, size_t(n_up - j)));
  ws.spread.clear();
  for (int j = at + 3; j < at + 13 && j <= n_up; ++j) ws.spread.push_back(sample_spread(ws, size_t(n_up - j)));
  return band_max <= p.ridge_spread_ratio * (median_of(ws.spread) + 1.0) ? at : -1;
}

// The mean profile across `line` (64 places along it), n_sky samples into the sky and the grid's
// run into the ground, with its statistics and sky_prefix's sums; false where the line misses the
// frame or the profile is too short or flat to fit.
bool profile_across(const cv::Mat& g, const Line& line, int n_sky, const ProfileGrid& pg, HazeHorizonWorkspace& ws,
                    ProfileStats& ps) {
  cv::Point2d p1, p2;
  if (!clip_to_image(line, g.size(), p1, p2)) return false;
  mean_profile(g, p1, p2, cv::Point2d(-line.a, -line.b), 64, n_sky, pg.n_ground, pg.step, ws);
  if (!profile_stats(ws.profile, ps)) return false;
  sky_prefix(ws);
  return true;
}

// The placing fit on the mean profile across `line`: offsets up to max_shift toward the sky (and
// as far toward the ground on the dehazed pass, else 2 samples), κ up to max_kappa_fraction × the
// ground run, or ridge_max_kappa_fraction on the ridge. Fills out's κ, R² and σ; true where the
// fit is kept: haze (κ ≥ min_kappa_px) that the model explains (R² ≥ min_r2) and a move, or a
// line on the ridge.
bool placing_fit(const cv::Mat& g, const Line& line, const ProfileGrid& pg, const HazeHorizonParams& p, bool both_ways,
                 bool on_ridge, HazeHorizonWorkspace& ws, Fit& best, HazeHorizonResult& out) {
  ProfileStats ps;
  if (!profile_across(g, line, pg.n_sky, pg, ws, ps)) return false;
  const int max_shift = int(p.max_shift_fraction * g.rows / pg.step);
  const double kappa_top = (on_ridge ? p.ridge_max_kappa_fraction : p.max_kappa_fraction) * pg.n_ground;
  best = search_offsets(ws, pg.n_sky, max_shift, both_ways ? max_shift : 2, 0.25, kappa_top, ps.yy);
  out.sigma_px = place_sigma(ws.sse_at, best.sse, ps.n) * pg.step;
  out.kappa_px = best.kappa * pg.step;
  out.r2 = 1.0 - best.sse / ps.sst;
  const bool moves = on_ridge || (both_ways ? best.s0 != 0 : best.s0 < 0);
  return out.kappa_px >= p.min_kappa_px && out.r2 >= p.min_r2 && moves;
}

// Two places of the horizon compared on the same samples: the fit from the ridge (`ridge`
// samples above `line`, its offset from there) and the fit from the line as found, each with the
// a, b, c that fit best at its (s0, κ), over the mean profile across `line` from the ridge's sky
// run to the line's ground run. Both have the same five parameters, so the smaller SSE is the
// better explanation. True where the ridge's is smaller: the band climbed is the fogged ground
// (a slow return of contrast that only a large κ from the ridge explains), not a bright band of
// the sky above a horizon found where it is (a sharp step that only the line's fit explains).
bool ridge_explains_better(const cv::Mat& g, const Line& line, const ProfileGrid& pg, int ridge, const Fit& from_ridge,
                           const Fit& from_line, HazeHorizonWorkspace& ws) {
  const int n_sky = pg.n_sky + ridge;
  ProfileStats ps;
  if (!profile_across(g, line, n_sky, pg, ws, ps)) return false;
  const auto sse = [&](double s0, double kappa) {
    const int i = n_sky + int(s0);
    if (i < 0 || i >= int(ws.profile.size())) return 1e300;
    exp_table(ws, kappa, ws.profile.size() + 4);
    return fit_sse(ws, i, ps.yy);
  };
  return sse(from_ridge.s0 - ridge, from_ridge.kappa) < sse(from_line.s0, from_line.kappa);
}

// Sky never shows below the horizon; clutter standing on the ground (blocks, crowns) shows it
// in its gaps. In haze the fogged ground nears the sky's level only close to the horizon, where
// the haze's air-light covers it, so below a line placed in haze, at the depths whose mean has
// left the sky's level (by 4 × the sky's spread + 1), hardly a pixel is as bright as the sky
// (its level less 3 × its spread + 1); below a line on the clutter's top, sky and clutter
// alternate along it. Returns the median share of such pixels over those depths, down to
// kBelowDepthFraction × height, −1 where no depth has left the sky's level.
constexpr double kBelowDepthFraction = 0.12;
constexpr int kBelowSkySamples = 13;  // the sky's level and spread: samples 3 … 13 above the line
double sky_share_below(const cv::Mat& g, const Line& line, double step, HazeHorizonWorkspace& ws) {
  cv::Point2d p1, p2;
  if (!clip_to_image(line, g.size(), p1, p2)) return -1;
  const cv::Point2d down(-line.a, -line.b);
  mean_profile(g, p1, p2, down, 64, kBelowSkySamples, 0, step, ws);
  double sky_sum = 0, sky_n = 0;
  ws.spread.clear();
  for (int k = 0; k + 3 <= kBelowSkySamples; ++k)
    if (ws.count[size_t(k)] >= 2) {
      sky_sum += ws.sum[size_t(k)];
      sky_n += ws.count[size_t(k)];
      ws.spread.push_back(sample_spread(ws, size_t(k)));
    }
  if (sky_n == 0) return -1;
  const double sky_level = sky_sum / sky_n, sky_spread = median_of(ws.spread);
  const int n_ground = std::max(2, int(kBelowDepthFraction * g.rows / step));
  mean_profile<true>(g, p1, p2, down, 64, 0, n_ground, step, ws, int(std::ceil(sky_level - 3.0 * sky_spread - 1.0)));
  ws.shares.clear();
  for (int k = 1; k <= n_ground; ++k) {
    const double c = ws.count[size_t(k)];
    if (c >= 2 && sky_level - ws.sum[size_t(k)] / c > 4.0 * (sky_spread + 1.0))
      ws.shares.push_back(ws.above[size_t(k)] / c);
  }
  return ws.shares.empty() ? -1.0 : median_of(ws.shares);
}

// In daylight the horizon is the brightest level along the normal: the sky darkens upward, and
// the ground downward, whether fogged (its air-light is the horizon's) or a sea mirroring the sky
// (its reflectance rises toward grazing, so its brightness falls away from the horizon). Where
// the mean profile under a placed line, to `depth` samples down, rises more than `rise` over its
// level at the line, the line lies in the sky above that ridge. Returns how many samples down the
// ridge's top lies (the first sample within rise / 2 of its highest level, each smoothed over
// ±1), 0 where the profile does not rise that much.
int ridge_below(const cv::Mat& g, const Line& line, double step, int depth, double rise, HazeHorizonWorkspace& ws) {
  cv::Point2d p1, p2;
  if (depth < 1 || !clip_to_image(line, g.size(), p1, p2)) return 0;
  constexpr int kHalf = 1;  // the smoothing's half-width, and the samples read above the line
  mean_profile(g, p1, p2, cv::Point2d(-line.a, -line.b), 64, kHalf, depth + kHalf, step, ws);
  const auto level = [&](int j) {  // j samples under the line; ws.profile[k] is k − kHalf under it
    double v = 0, c = 0;
    for (int k = j; k <= j + 2 * kHalf; ++k)
      if (ws.profile[size_t(k)] >= 0) {
        v += ws.profile[size_t(k)];
        c += 1;
      }
    return c > 0 ? v / c : -1.0;
  };
  const double at = level(0);
  if (at < 0) return 0;
  double top = at;
  for (int j = 1; j <= depth; ++j) top = std::max(top, level(j));
  if (top - at <= rise) return 0;
  int j = 1;
  while (level(j) < top - 0.5 * rise) ++j;
  return j;
}

// place_in_haze's ridge test on the placed `line`, down to the line as found (`out.shift_px`
// above it) and 2 samples past: the line moved down to the ridge's top. Returns whether it moved.
bool settle_on_ridge(const cv::Mat& g, Line& line, double step, const HazeHorizonParams& p, HazeHorizonWorkspace& ws,
                     HazeHorizonResult& out) {
  if (p.max_rise_below <= 0) return false;
  const int depth = int(std::max(out.shift_px, 0.0) / step) + 2;
  const int down = ridge_below(g, line, step, depth, p.max_rise_below, ws);
  line.c += down * step;  // toward the ground
  out.shift_px -= down * step;
  return down > 0;
}
}  // namespace

HazeHorizonResult place_in_haze(const cv::Mat& g, Line& line, const HazeHorizonParams& p, HazeHorizonWorkspace& ws,
                                bool both_ways) {
  HazeHorizonResult out;
  cv::Point2d p1, p2;
  if (!p.enabled || g.empty() || !clip_to_image(line, g.size(), p1, p2)) return out;
  const Line found = line;
  // At most ~120 samples across the profile, whatever the frame's size.
  ProfileGrid pg;
  pg.step = std::max(1.0, (p.sky_fraction + p.ground_fraction) * g.rows / 120.0);
  pg.n_sky = std::max(4, int(p.sky_fraction * g.rows / pg.step));
  pg.n_ground = std::max(8, int(p.ground_fraction * g.rows / pg.step));
  // From the air-light's ridge where there is one: the line itself where it lies at the ridge or
  // above it (from high up κ is large there too), or the ridge climbed to. Within the placing
  // fit's reach the first pass needs no ridge, its own fit reaching as far, and the dehazed pass
  // takes it; beyond, the ridge's fit must explain the profile better than the line's.
  const int reach = int(p.max_shift_fraction * g.rows / pg.step);
  int ridge = p.ridge_reach_fraction > 0 ? ridge_above(g, line, pg.step, p, ws) : -1;
  if (!both_ways && ridge <= reach) ridge = -1;
  const bool weigh = ridge > reach;
  const double ridge_px = std::max(ridge, 0) * pg.step;
  Line at = line;
  at.c -= ridge_px;  // toward the sky
  Fit from_ridge, from_line;
  HazeHorizonResult ridge_out, line_out;
  const bool ridge_fits = ridge >= 0 && placing_fit(g, at, pg, p, both_ways, true, ws, from_ridge, ridge_out);
  const bool need_line = !ridge_fits || weigh;  // a near ridge that fits is taken without the line's fit
  const bool line_fits = need_line && placing_fit(g, line, pg, p, both_ways, false, ws, from_line, line_out);
  const bool on_ridge = ridge_fits && (!weigh || ridge_explains_better(g, line, pg, ridge, from_ridge, from_line, ws));
  if (!on_ridge && !line_fits) return line_out;
  if (!on_ridge) at = line;
  const Fit& best = on_ridge ? from_ridge : from_line;
  out = on_ridge ? ridge_out : line_out;
  out.moved = true;
  out.shift_px = (on_ridge ? ridge_px : 0.0) - best.s0 * pg.step;
  line = at;
  line.c += best.s0 * pg.step;  // toward the sky for s0 < 0: the points p + shift·n are the new line
  // A line the fit placed above the ridge is not in haze's shape: the knee search, which reads
  // that shape further toward the sky, is not made, and a knee found above the ridge comes down.
  const bool settled = settle_on_ridge(g, line, pg.step, p, ws, out);
  if (p.knee_reach_fraction > 0 && !settled) {
    find_knee(g, line, pg, best.kappa, p, ws, out);
    settle_on_ridge(g, line, pg.step, p, ws, out);
  }
  if (p.max_sky_below > 0 && sky_share_below(g, line, pg.step, ws) >= p.max_sky_below) {
    line = found;  // the profile's knee is the clutter's top, not a horizon in haze
    return HazeHorizonResult{};
  }
  return out;
}

}  // namespace horizon::refine
