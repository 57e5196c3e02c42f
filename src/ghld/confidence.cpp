#include "ghld/confidence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace horizon::ghld {

void ConfidenceParams::validate() const {
  if (!std::isfinite(bias)) throw Error("GHLD confidence: the bias must be finite");
  for (double w : weights)
    if (!std::isfinite(w)) throw Error("GHLD confidence: every weight must be finite");
  for (const auto* m : {&dark, &haze}) {
    if (!*m) continue;
    const char* which = m == &dark ? "dark-sky" : "haze";
    if (!std::isfinite((*m)->bias)) throw Error(std::string("GHLD confidence: the ") + which + " bias must be finite");
    for (double w : (*m)->weights)
      if (!std::isfinite(w)) throw Error(std::string("GHLD confidence: every ") + which + " weight must be finite");
  }
}

// Integer sums without a branch on the mask, so that the loop vectorises.
double smoothness_factor(const cv::Mat& gray8, const cv::Mat& sky_mask) {
  int64_t all = 0, in = 0, n_in = 0;
  for (int y = 0; y + 1 < gray8.rows; ++y) {
    const uint8_t* g = gray8.ptr<uint8_t>(y);
    const uint8_t* gd = gray8.ptr<uint8_t>(y + 1);
    const uint8_t* m = sky_mask.ptr<uint8_t>(y);
    int64_t row_all = 0, row_in = 0, row_n_in = 0;
    const int n = gray8.cols - 1;
    for (int x = 0; x < n; ++x) {
      const int32_t d = std::abs(int32_t(g[x + 1]) - int32_t(g[x])) + std::abs(int32_t(gd[x]) - int32_t(g[x]));
      const int64_t inside = -int64_t(m[x] != 0);  // all ones inside the mask
      row_all += d;
      row_in += d & inside;
      row_n_in -= inside;
    }
    all += row_all;
    in += row_in;
    n_in += row_n_in;
  }
  const int64_t n_all = int64_t(std::max(gray8.rows - 1, 0)) * std::max(gray8.cols - 1, 0);
  const int64_t out = all - in, n_out = n_all - n_in;
  if (n_in == 0 || n_out == 0) return 0.0;
  const double t_sky = double(in) / double(n_in), t_ground = double(out) / double(n_out);
  if (t_ground <= 1e-9) return 0.0;  // nothing to tell them apart
  return std::clamp(3.0 * (1.0 - t_sky / t_ground), 0.0, 1.0);
}

namespace {
// Share of the frame [−0.5, w − 0.5] × [−0.5, h − 0.5] on the positive side of `line`: the
// rectangle clipped by the half-plane (one Sutherland–Hodgman pass), its area by the shoelace.
double positive_share(const Line& line, cv::Size s) {
  const double x0 = -0.5, y0 = -0.5, x1 = s.width - 0.5, y1 = s.height - 0.5;
  const std::array<cv::Point2d, 4> rect{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
  std::array<cv::Point2d, 5> poly;  // a convex quadrilateral cut by a line has at most 5 corners
  size_t n = 0;
  for (size_t i = 0; i < rect.size(); ++i) {
    const cv::Point2d &p = rect[i], &q = rect[(i + 1) % rect.size()];
    const double dp = line.signed_distance(p), dq = line.signed_distance(q);
    if (dp >= 0) poly[n++] = p;
    if ((dp >= 0) != (dq >= 0)) poly[n++] = p + (q - p) * (dp / (dp - dq));
  }
  double twice_area = 0;
  for (size_t i = 0; i < n; ++i) twice_area += poly[i].cross(poly[(i + 1) % n]);
  return std::clamp(0.5 * std::fabs(twice_area) / (double(s.width) * s.height), 0.0, 1.0);
}
}  // namespace

void measure_line_geometry(const Line& line, const std::vector<cv::Point2d>& pts, cv::Size s, LineEvidence& ev) {
  ev.sky_fraction = positive_share(line, s);
  ev.residual = 1.0;
  ev.span = 0.0;
  cv::Point2d p1, p2;
  if (pts.empty() || !clip_to_image(line, s, p1, p2)) return;
  double tmin = 1e18, tmax = -1e18;
  // The median |distance| by a 64-bin histogram over [0, height/4): enough resolution for a
  // factor, and no allocation.
  std::array<int, 64> hist{};
  const double bin = std::max(1e-9, 0.25 * s.height / hist.size());
  for (const auto& q : pts) {
    const double t = q.x * line.b - q.y * line.a;
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
    hist[std::min(hist.size() - 1, size_t(std::fabs(line.signed_distance(q)) / bin))]++;
  }
  size_t k = 0;
  for (int acc = 0; k < hist.size(); ++k)
    if ((acc += hist[k]) * 2 >= int(pts.size())) break;
  ev.residual = (double(k) + 0.5) * bin / s.height;
  ev.span = std::clamp((tmax - tmin) / std::max(1.0, cv::norm(p2 - p1)), 0.0, 1.0);
}

std::array<double, kConfidenceFeatures> confidence_features(const LineEvidence& ev) {
  auto lg = [](double f) { return std::log(std::clamp(f, 0.01, 1.0)); };
  return {lg(ev.sky_score),
          lg(ev.support),
          lg(ev.smoothness),
          lg(ev.sharpness),
          lg(2.0 * std::min(ev.sky_fraction, 1.0 - ev.sky_fraction)),
          std::log(std::clamp(ev.residual, 1e-3, 1.0)),
          lg(ev.span),
          ev.sky_darker ? 1.0 : 0.0,
          ev.thin_sky ? 1.0 : 0.0,
          ev.against_prior ? 1.0 : 0.0};
}

double confidence_from_evidence(const LineEvidence& ev, const ConfidenceParams& p) {
  if (!p.calibrated) {
    const double raw = ev.sky_score * ev.support * ev.smoothness * ev.sharpness;
    return std::clamp(ev.against_prior ? 0.5 * raw : raw, 0.0, 1.0);
  }
  const auto f = confidence_features(ev);
  const ConfidenceModel* own = ev.sky_darker && p.dark ? &*p.dark : ev.haze_placed && p.haze ? &*p.haze : nullptr;
  double z = own ? own->bias : p.bias;
  const auto& w = own ? own->weights : p.weights;
  for (size_t i = 0; i < f.size(); ++i) z += w[i] * f[i];
  return 1.0 / (1.0 + std::exp(-std::clamp(z, -40.0, 40.0)));
}

}  // namespace horizon::ghld
