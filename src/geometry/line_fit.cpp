#include "geometry/line_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>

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

namespace {
// The extent of `pts` along `line`'s direction.
double span_along(const Line& line, const std::vector<cv::Point2d>& pts) {
  double tmin = 1e18, tmax = -1e18;
  for (auto& q : pts) {
    const double t = q.x * line.b - q.y * line.a;
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  return tmax - tmin;
}
}  // namespace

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
  out.noise_px = neighbour_noise(ws);
  // The boundary's bend (a lens's distortion, the Earth's curve) is no clutter: r's least-squares
  // t² term is taken out, so that a bowed clean edge keeps its place too.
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
  for (const auto& q : ws.tr)
    ws.values.push_back(q.second - bend * ((q.first - t_mean) * (q.first - t_mean) - t2_mean));
  out.shift_px = quantile_of(ws.values, p.quantile) + normal_upper_quantile(p.quantile) * out.noise_px;
  out.line = Line{start.a, start.b, start.c - out.shift_px};
  out.valid = std::isfinite(out.shift_px);
  return out;
}

}  // namespace horizon
