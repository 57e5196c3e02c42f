#include "geometry/line_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace horizon {

std::optional<Line> fit_line_tls(const std::vector<cv::Point2d>& pts) {
  if (pts.size() < 2) return std::nullopt;
  double mx = 0, my = 0;
  for (auto& p : pts) {
    mx += p.x;
    my += p.y;
  }
  mx /= double(pts.size());
  my /= double(pts.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (auto& p : pts) {
    const double dx = p.x - mx, dy = p.y - my;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  if (sxx + syy <= 1e-12) return std::nullopt;
  // Direction = principal eigenvector of the scatter matrix.
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  return Line::from_angle_point(angle, {mx, my});
}

SkyBySide sky_by_side(const Line& line, const cv::Mat& mask) {
  long long pos_n = 0, pos_sky = 0, neg_n = 0, neg_sky = 0;
  const int step = std::max(1, std::min(mask.cols, mask.rows) / 64);
  const int nx = (mask.cols + step - 1) / step;  // sampled columns x = k·step
  auto count_sky = [&](const uint8_t* M, int k0, int k1) {
    long long n = 0;
    if (step == 1) {
      for (int k = k0; k < k1; ++k) n += M[k] != 0;  // vectorises
    } else {
      for (int k = k0; k < k1; ++k) n += M[k * step] != 0;
    }
    return n;
  };
  for (int y = 0; y < mask.rows; y += step) {
    const uint8_t* M = mask.ptr<uint8_t>(y);
    // a·x + b·y + c is monotone in x (a product and two sums, each rounding monotonically), so the
    // sampled columns on the positive side are a prefix or a suffix of the row: bisect for the
    // first column whose side differs from column 0's, with the very same evaluation, and count
    // the sky on each side. The counts are those of testing every sample.
    auto positive = [&](int k) { return line.signed_distance({double(k * step), double(y)}) > 0; };
    const bool first = positive(0);
    int lo = 1, hi = nx;
    while (lo < hi) {
      const int mid = lo + (hi - lo) / 2;
      if (positive(mid) != first)
        hi = mid;
      else
        lo = mid + 1;
    }
    const long long sky_head = count_sky(M, 0, lo), sky_tail = count_sky(M, lo, nx);
    const long long n_head = lo, n_tail = nx - lo;
    if (first) {
      pos_n += n_head;
      pos_sky += sky_head;
      neg_n += n_tail;
      neg_sky += sky_tail;
    } else {
      neg_n += n_head;
      neg_sky += sky_head;
      pos_n += n_tail;
      pos_sky += sky_tail;
    }
  }
  SkyBySide out;
  out.positive = pos_n ? double(pos_sky) / double(pos_n) : 0;
  out.negative = neg_n ? double(neg_sky) / double(neg_n) : 0;
  return out;
}

Line orient_toward_mask(const Line& line, const cv::Mat& mask) {
  const SkyBySide f = sky_by_side(line, mask);
  return f.positive >= f.negative ? line : line.flipped();
}

double boundary_support(const Line& line, const std::vector<cv::Point2d>& points, double max_distance_px) {
  if (points.empty()) return 0.0;
  size_t near = 0;
  for (auto& q : points) near += std::fabs(line.signed_distance(q)) < max_distance_px;
  return double(near) / double(points.size());
}

bool agrees_with_prior(const Line& d, const Line& p, cv::Size s, double max_angle_deg, double max_offset_fraction) {
  if (angle_diff_deg(d.angle_deg(), p.angle_deg()) > max_angle_deg) return false;
  const cv::Point2d c(0.5 * (s.width - 1), 0.5 * (s.height - 1));
  // Same sky side: the normals point the same way.
  if (d.a * p.a + d.b * p.b <= 0) return false;
  // Offset between the lines at the image centre, along the prior's normal.
  return std::fabs(d.signed_distance(c) - p.signed_distance(c)) <= max_offset_fraction * s.height;
}

double span_along(const Line& line, const std::vector<cv::Point2d>& pts) {
  if (pts.empty()) return 0.0;
  double tmin = 1e18, tmax = -1e18;
  for (auto& q : pts) {
    const double t = q.x * line.b - q.y * line.a;
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  return tmax - tmin;
}

bool fit_line_in_shrinking_band(const std::vector<cv::Point2d>& points, const BandFitParams& p, BandFitWorkspace& ws,
                                Line& line, std::vector<cv::Point2d>& inliers) {
  bool accepted = false;
  double band = p.first_band_px;
  for (int it = 0; it < p.iterations; ++it) {
    ws.pts.clear();
    for (auto& q : points)
      if (std::fabs(line.signed_distance(q)) < band) ws.pts.push_back(q);
    const auto fit = fit_line_tls(ws.pts);
    if (!fit || ws.pts.size() < p.min_points) break;
    // Points bunched on a short piece of boundary fix no direction.
    if (p.min_span_px > 0 && span_along(*fit, ws.pts) < p.min_span_px) break;
    line = *fit;
    inliers = ws.pts;
    accepted = true;
    ws.res.clear();
    for (auto& q : inliers) ws.res.push_back(std::fabs(line.signed_distance(q)));
    std::nth_element(ws.res.begin(), ws.res.begin() + long(ws.res.size() / 2), ws.res.end());
    band = std::max(p.min_band_px, 3.0 * 1.4826 * ws.res[ws.res.size() / 2]);
  }
  return accepted;
}

namespace {
// The moments of (t, r) that a least-squares fit r = α + β·t needs.
struct FitMoments {
  double n = 0, t = 0, r = 0, tt = 0, tr = 0;
  void add(double ti, double ri) {
    n += 1;
    t += ti;
    r += ri;
    tt += ti * ti;
    tr += ti * ri;
  }
  FitMoments minus(const FitMoments& o) const { return {n - o.n, t - o.t, r - o.r, tt - o.tt, tr - o.tr}; }
  // α (at t = 0) and β; false when the points fix no slope.
  bool solve(double& alpha, double& beta) const {
    const double det = n * tt - t * t;
    if (n < 3 || !(det > 1e-9 * n * n)) return false;
    beta = (n * tr - t * r) / det;
    alpha = (r - beta * t) / n;
    return true;
  }
};

// γ of the least-squares r = α + β·t + γ·t²: the boundary's bend, which the jackknife would
// read as a slope that depends on the block left out (a horizon's own curvature, a hill).
double quadratic_term(const std::vector<cv::Point2d>& points, const Line& line, cv::Point2d c, cv::Point2d dir) {
  cv::Matx33d A = cv::Matx33d::zeros();
  cv::Vec3d b(0, 0, 0);
  for (const auto& p : points) {
    const double t = (p - c).dot(dir), r = line.signed_distance(p);
    const cv::Vec3d f(1, t, t * t);
    A += f * f.t();
    b += r * f;
  }
  cv::Vec3d x;
  if (!cv::solve(A, b, x, cv::DECOMP_CHOLESKY) || !std::isfinite(x[2])) return 0;
  return x[2];
}
}  // namespace

LineFitSigma line_fit_sigma(const std::vector<cv::Point2d>& points, const Line& line, int blocks) {
  constexpr int kMaxBlocks = 16;
  LineFitSigma out;
  blocks = std::clamp(blocks, 4, kMaxBlocks);
  if (points.size() < size_t(2 * blocks)) return out;
  const cv::Point2d dir(-line.b, line.a);  // along the line
  cv::Point2d c(0, 0);
  double t_min = 1e300, t_max = -1e300;
  for (const auto& p : points) c += p;
  c *= 1.0 / double(points.size());
  for (const auto& p : points) {
    const double t = (p - c).dot(dir);
    t_min = std::min(t_min, t);
    t_max = std::max(t_max, t);
  }
  if (!(t_max - t_min > 1e-6)) return out;
  const double bend = quadratic_term(points, line, c, dir);
  std::array<FitMoments, kMaxBlocks> block{};
  FitMoments all;
  for (const auto& p : points) {
    const double t = (p - c).dot(dir), r = line.signed_distance(p) - bend * t * t;
    const int k = std::min(blocks - 1, int((t - t_min) / (t_max - t_min) * blocks));
    block[size_t(k)].add(t, r);
    all.add(t, r);
  }
  std::array<double, kMaxBlocks> alpha{}, beta{};
  int used = 0;
  for (int k = 0; k < blocks; ++k) {
    if (block[size_t(k)].n == 0) continue;
    if (!all.minus(block[size_t(k)]).solve(alpha[size_t(used)], beta[size_t(used)])) return out;
    ++used;
  }
  if (used < 4) return out;
  double ma = 0, mb = 0, va = 0, vb = 0;
  for (int k = 0; k < used; ++k) {
    ma += alpha[size_t(k)] / used;
    mb += beta[size_t(k)] / used;
  }
  for (int k = 0; k < used; ++k) {
    va += (alpha[size_t(k)] - ma) * (alpha[size_t(k)] - ma);
    vb += (beta[size_t(k)] - mb) * (beta[size_t(k)] - mb);
  }
  const double scale = double(used - 1) / used;
  out.offset_px = std::sqrt(scale * va);
  out.angle_rad = std::atan(std::sqrt(scale * vb));
  out.centre_px = c;
  out.valid = std::isfinite(out.offset_px) && std::isfinite(out.angle_rad);
  return out;
}

namespace {
// The upper `q` quantile of the standard normal: Φ(z) = 1 − q, by bisection.
double normal_upper_quantile(double q) {
  double lo = 0, hi = 8;
  for (int i = 0; i < 60; ++i) {
    const double z = 0.5 * (lo + hi);
    (0.5 * std::erfc(z / std::sqrt(2.0)) > q ? lo : hi) = z;
  }
  return 0.5 * (lo + hi);
}

// The q-quantile of v (reordered).
double quantile_of(std::vector<double>& v, double q) {
  auto at = v.begin() + long(q * double(v.size() - 1));
  std::nth_element(v.begin(), at, v.end());
  return *at;
}

// σ of the edge's noise: the robust σ of the differences of neighbouring points along t, / √2.
double neighbour_noise(FloorFitWorkspace& ws) {
  std::sort(ws.tr.begin(), ws.tr.end());
  ws.values.clear();
  for (size_t i = 1; i < ws.tr.size(); ++i) ws.values.push_back(std::fabs(ws.tr[i].second - ws.tr[i - 1].second));
  auto mid = ws.values.begin() + long(ws.values.size() / 2);
  std::nth_element(ws.values.begin(), mid, ws.values.end());
  return 1.4826 * *mid / std::sqrt(2.0);
}
}  // namespace

namespace {
// A line v = s + δ·t in the (t, v) coordinates of the points: t along `start`, centred; v the
// distance toward the sky.
struct TLine {
  double s = 0, delta = 0;
  double above(const FloorFitWorkspace& ws, const std::vector<double>& v, size_t k) const {
    return v[k] - delta * ws.tc[k] - s;
  }
};

// How many points lie within tol of the line, and how many lie farther below it (the count
// stops once more than max_below do).
struct FloorCount {
  size_t on = 0, below = 0;
};
FloorCount count_floor(const FloorFitWorkspace& ws, const std::vector<double>& v, TLine l, double tol,
                       size_t max_below = SIZE_MAX) {
  FloorCount c;
  for (size_t k = 0; k < v.size() && c.below <= max_below; ++k) {
    const double d = l.above(ws, v, k);
    c.on += std::fabs(d) <= tol;
    c.below += d < -tol;
  }
  return c;
}

// Least squares over the points k in [lo, hi) within tol of `near` (all of them when tol < 0).
// False with fewer than 3 points or no spread in t.
bool fit_stretch(const FloorFitWorkspace& ws, const std::vector<double>& v, size_t lo, size_t hi, TLine near,
                 double tol, TLine& out) {
  double st = 0, sv = 0, stt = 0, stv = 0, n = 0;
  for (size_t k = lo; k < hi; ++k) {
    if (tol >= 0 && std::fabs(near.above(ws, v, k)) > tol) continue;
    const double t = ws.tc[k];
    st += t, sv += v[k], stt += t * t, stv += t * v[k], n += 1;
  }
  const double den = n * stt - st * st;
  if (n < 3 || !(den > 1e-9)) return false;
  const double delta = (n * stv - st * sv) / den;
  out = {(sv - delta * st) / n, delta};
  return std::isfinite(out.s) && std::isfinite(out.delta);
}

// Whether the run of points on `l` that holds [i, i + w) ends, at each end that is not the
// boundary's own, where clutter stands up from it: one of the p.end_look points beyond the end
// lies more than p.end_rise_tols·tol above the line. A tree's or a wall's side is steep, where
// terrain (a hill's flank) leaves its tangent gradually.
bool ends_at_clutter(const FloorFitWorkspace& ws, const std::vector<double>& v, size_t i, size_t w, TLine l, double tol,
                     const FloorFitParams& p) {
  const size_t n = v.size();
  size_t lo = i, hi = i + w - 1;
  while (lo > 0 && std::fabs(l.above(ws, v, lo - 1)) <= tol) --lo;
  while (hi + 1 < n && std::fabs(l.above(ws, v, hi + 1)) <= tol) ++hi;
  auto rises = [&](size_t end, bool left) {
    for (int j = 1; j <= p.end_look; ++j) {
      if (left ? end < size_t(j) : end + size_t(j) >= n) return false;
      if (l.above(ws, v, left ? end - size_t(j) : end + size_t(j)) > p.end_rise_tols * tol) return true;
    }
    return false;
  };
  return (lo == 0 || rises(lo, true)) && (hi + 1 >= n || rises(hi, false));
}

// The straight stretch of the boundary v (sorted by t) that the horizon shows along, if any.
// Each run of p.window neighbouring points that lies on a line (RMS ≤ tol / 2, tilt within
// ±max_tilt) proposes that line. A proposal is no floor when more than the quantile's share of
// the points lie farther than tol below it (sky cannot show below the horizon; the quantile
// allows for the segmentation's leaks), or when its run does not end at clutter. The proposal
// holding the most points within tol wins and is refitted through them. Clutter's tops are bumps
// and roofs, not runs on one line under everything else.
bool straight_floor(const FloorFitWorkspace& ws, const std::vector<double>& v, const FloorFitParams& p, double tol,
                    TLine& best, size_t& on) {
  const size_t n = v.size(), w = size_t(std::max(3, p.window));
  const auto leaks = size_t(p.quantile * double(n));
  bool found = false;
  on = 0;
  for (size_t i = 0; i + w <= n; i += std::max<size_t>(1, w / 2)) {
    TLine l;
    if (!fit_stretch(ws, v, i, i + w, {}, -1, l) || std::fabs(l.delta) > p.max_tilt) continue;
    double rss = 0;
    for (size_t k = i; k < i + w; ++k) rss += l.above(ws, v, k) * l.above(ws, v, k);
    if (rss > 0.25 * tol * tol * double(w) || !ends_at_clutter(ws, v, i, w, l, tol, p)) continue;
    const FloorCount c = count_floor(ws, v, l, tol, leaks);  // the pass over every point, last
    if (c.below > leaks || c.on <= on) continue;
    found = true, on = c.on, best = l;
  }
  for (int it = 0; found && it < 2; ++it) fit_stretch(ws, v, 0, n, best, tol, best);
  if (found) on = count_floor(ws, v, best, tol).on;
  return found && std::fabs(best.delta) <= p.max_tilt;
}

// Fills ws.tc (t − its mean) and ws.values (r less the boundary's least-squares bend: its t²
// term, a lens's distortion or the Earth's curve, no clutter), from ws.tr; returns t's mean.
double detrend(FloorFitWorkspace& ws) {
  double t_mean = 0;
  for (const auto& q : ws.tr) t_mean += q.first / double(ws.tr.size());
  cv::Matx33d A = cv::Matx33d::zeros();
  cv::Vec3d b(0, 0, 0), x(0, 0, 0);
  for (const auto& q : ws.tr) {
    const double t = q.first - t_mean;
    const cv::Vec3d f(1, t, t * t);
    A += f * f.t();
    b += q.second * f;
  }
  const double bend = cv::solve(A, b, x, cv::DECOMP_CHOLESKY) && std::isfinite(x[2]) ? x[2] : 0.0;
  double t2_mean = 0;
  for (const auto& q : ws.tr) t2_mean += (q.first - t_mean) * (q.first - t_mean) / double(ws.tr.size());
  ws.values.clear();
  ws.tc.clear();
  for (const auto& q : ws.tr) {
    ws.tc.push_back(q.first - t_mean);
    ws.values.push_back(q.second - bend * ((q.first - t_mean) * (q.first - t_mean) - t2_mean));
  }
  return t_mean;
}
}  // namespace

FloorFit fit_line_floor(const std::vector<cv::Point2d>& points, const Line& start, const FloorFitParams& p,
                        FloorFitWorkspace& ws) {
  FloorFit out;
  const cv::Point2d dir(-start.b, start.a);
  ws.tr.clear();
  for (const auto& q : points) {
    const double r = start.signed_distance(q);
    if (r >= -p.ground_band_px) ws.tr.emplace_back(q.dot(dir), r);
  }
  if (ws.tr.size() < 8) return out;
  // Both estimates of the edge's noise err high, each through a nuisance of its own (the
  // clutter's roughness; the sky's structure and the slope's approximation): the smaller holds.
  out.noise_px = neighbour_noise(ws);  // sorts ws.tr by t
  if (p.edge_noise_px >= 0) out.noise_px = std::min(out.noise_px, p.edge_noise_px);
  const double t_mean = detrend(ws), n = double(ws.tr.size());
  // The floor parallel to `start`.
  ws.tmp = ws.values;
  TLine floor{quantile_of(ws.tmp, p.quantile) + normal_upper_quantile(p.quantile) * out.noise_px, 0.0};
  const double tol = p.support_sigmas * std::max(out.noise_px, p.min_noise_px);
  size_t on = count_floor(ws, ws.values, floor, tol).on;
  // Turned onto a straight stretch, on the distances as they are: over a ragged boundary the
  // least-squares bend is the clutter's, and a stretch is straight in the image.
  if (p.max_tilt > 0 && double(on) < p.clean_support * n) {
    ws.raw.clear();
    for (const auto& q : ws.tr) ws.raw.push_back(q.second);
    TLine stretch;
    size_t stretch_on = 0;
    if (straight_floor(ws, ws.raw, p, tol, stretch, stretch_on) && stretch_on > on &&
        double(stretch_on) >= std::max(8.0, p.min_support * n))
      floor = stretch, on = stretch_on;
  }
  out.support = double(on) / n;
  out.shift_px = floor.s;
  out.tilt_rad = std::atan(floor.delta);
  // The points on r = s + δ·(t − t_mean), back in the image: n·q + c − δ·(d·q − t_mean) − s = 0,
  // over |n − δ·d| = √(1 + δ²) since d ⟂ n.
  const double norm = std::sqrt(1.0 + floor.delta * floor.delta);
  out.line = Line{(start.a - floor.delta * dir.x) / norm, (start.b - floor.delta * dir.y) / norm,
                  (start.c + floor.delta * t_mean - floor.s) / norm};
  out.valid = std::isfinite(floor.s) && std::isfinite(floor.delta);
  return out;
}

}  // namespace horizon
