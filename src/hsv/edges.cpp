#include "hsv/edges.hpp"
#include "horizon/angles.hpp"

#include "geometry/line_fit.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace horizon::hsv {

void CannyParams::validate() const {
  if (!(color_min > 0 && color_per_noise >= 0 && color_per_contrast >= 0 && space_fraction > 0))
    throw Error("Canny parameters: sigmas must be > 0");
  if (!(high_percentile > 0 && high_percentile < 1 && low_ratio > 0 && low_ratio < 1))
    throw Error("Canny parameters: high_percentile and low_ratio must be in (0, 1)");
}
void HoughParams::validate() const {
  if (!(votes_fraction > 0 && min_length_fraction > 0 && max_gap_fraction >= 0))
    throw Error("Hough parameters: fractions must be > 0");
  if (!(collinear_deg > 0 && collinear_px > 0 && agreement_offset_px > 0))
    throw Error("Hough parameters: picking tolerances must be > 0");
}

double noise_sigma_immerkaer(const cv::Mat& g) {
  if (g.cols < 3 || g.rows < 3) return 0;
  const cv::Mat N = (cv::Mat_<float>(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat r;
  cv::filter2D(g, r, CV_32F, N, {-1, -1}, 0, cv::BORDER_REFLECT);
  const double sum = cv::sum(cv::abs(r(cv::Rect(1, 1, g.cols - 2, g.rows - 2))))[0];
  return std::sqrt(kPi / 2) * sum / (6.0 * (g.cols - 2) * (g.rows - 2));
}

void bilateral_filter_rows_u8(const cv::Mat& g, int d, double sigma_color, double sigma_space, cv::Mat& out) {
  if (g.type() != CV_8UC1 || d < 1) throw Error("bilateral filter: expected an 8-bit grey image and a diameter >= 1");
  const int H = g.rows, W = g.cols;
  // OpenCV's radius for a given diameter: d/2, but at least 1 (so d = 1 filters a 3 × 3 window).
  const int r = std::max(d / 2, 1);
  // row_constant[y]: every pixel of row y has the value of its first.
  std::vector<uint8_t> row_constant(static_cast<size_t>(H));
  for (int y = 0; y < H; ++y) {
    const uint8_t* row = g.ptr<uint8_t>(y);
    uint8_t c = 1;
    for (int x = 1; x < W; ++x) c &= uint8_t(row[x] == row[0]);
    row_constant[size_t(y)] = c;
  }
  // Row y needs the filter unless the rows y − r … y + r inside the image (the border reflects
  // rows of the image) are constant with row y's value.
  auto keeps_value = [&](int y) {
    const uint8_t v = g.ptr<uint8_t>(y)[0];
    for (int yy = std::max(0, y - r); yy <= std::min(H - 1, y + r); ++yy)
      if (!row_constant[size_t(yy)] || g.ptr<uint8_t>(yy)[0] != v) return false;
    return true;
  };
  int y0 = H, y1 = 0;  // the rows to filter: [y0, y1)
  for (int y = 0; y < H; ++y)
    if (!keeps_value(y)) {
      y0 = std::min(y0, y);
      y1 = y + 1;
    }
  g.copyTo(out);
  if (y0 >= y1) return;
  cv::Mat band;
  cv::bilateralFilter(g.rowRange(y0, y1), band, d, sigma_color, sigma_space);
  band.copyTo(out.rowRange(y0, y1));
}

CannyResult adaptive_bilateral_canny(const cv::Mat& g, const CannyParams& p) {
  CannyResult out;
  cv::Scalar mean, sd;
  cv::meanStdDev(g, mean, sd);
  out.sigma_color = std::max({p.color_min, p.color_per_noise * noise_sigma_immerkaer(g), p.color_per_contrast * sd[0]});
  out.sigma_space = std::clamp(p.space_fraction * std::max(g.cols, g.rows), 2.0, 8.0);
  const int d = std::min(15, 2 * int(std::ceil(2 * out.sigma_space)) + 1);
  cv::Mat f;
  bilateral_filter_rows_u8(g, d, out.sigma_color, out.sigma_space, f);  // = cv::bilateralFilter
  cv::Mat gx, gy, mag;
  cv::Sobel(f, gx, CV_32F, 1, 0, 3);
  cv::Sobel(f, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, mag);
  std::vector<float> v;
  v.reserve(mag.total() / 8);
  for (int y = 0; y < mag.rows; ++y) {
    const float* m = mag.ptr<float>(y);
    for (int x = 0; x < mag.cols; ++x)
      if (m[x] > 1.0f) v.push_back(m[x]);
  }
  if (v.empty()) {
    out.edges = cv::Mat::zeros(g.size(), CV_8U);
    return out;
  }
  const size_t k = std::min(v.size() - 1, size_t(p.high_percentile * double(v.size())));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  const float vmax = *std::max_element(v.begin(), v.end());
  out.high = std::min(double(v[k]), 0.95 * vmax);  // the strongest edges always pass
  out.low = p.low_ratio * out.high;
  cv::Canny(f, out.edges, out.low, out.high, 3, true);
  return out;
}

HoughPick pick_horizon_segments(const cv::Mat& edges, const cv::Mat& mask, const HoughParams& p) {
  HoughPick out;
  const double longer = std::max(edges.cols, edges.rows);
  cv::HoughLinesP(edges, out.segments, 1, kRadPerDeg, std::max(10, int(p.votes_fraction * longer)),
                  p.min_length_fraction * longer, p.max_gap_fraction * longer);
  if (out.segments.empty()) return out;
  auto at = [&](double x, double y) {
    const int xi = int(std::lround(x)), yi = int(std::lround(y));
    if (xi < 0 || yi < 0 || xi >= mask.cols || yi >= mask.rows) return -1;
    return mask.at<uint8_t>(yi, xi) ? 1 : 0;
  };
  auto agreement = [&](const cv::Vec4i& s) {
    const cv::Point2d a(s[0], s[1]), b(s[2], s[3]);
    const double len = cv::norm(b - a);
    if (len < 1) return 0.0;
    const cv::Point2d n((a.y - b.y) / len, (b.x - a.x) / len);
    int agree = 0, total = 0;
    for (double t = 0; t <= len; t += 2) {
      const cv::Point2d q = a + (b - a) * (t / len);
      const int s1 = at(q.x + p.agreement_offset_px * n.x, q.y + p.agreement_offset_px * n.y);
      const int s2 = at(q.x - p.agreement_offset_px * n.x, q.y - p.agreement_offset_px * n.y);
      if (s1 < 0 || s2 < 0) continue;
      ++total;
      agree += s1 != s2;
    }
    return total ? double(agree) / total : 0.0;
  };
  std::vector<double> agr(out.segments.size()), len(out.segments.size());
  size_t best = 0;
  double best_score = -1;
  for (size_t i = 0; i < out.segments.size(); ++i) {
    const auto& s = out.segments[i];
    len[i] = std::hypot(double(s[2] - s[0]), double(s[3] - s[1]));
    agr[i] = agreement(s);
    if (len[i] * agr[i] > best_score) {
      best_score = len[i] * agr[i];
      best = i;
    }
  }
  if (best_score <= 0) return out;
  const auto& b = out.segments[best];
  const Line bl = Line::through({double(b[0]), double(b[1])}, {double(b[2]), double(b[3])});
  std::vector<cv::Point2d> pts;
  double w_agree = 0, w = 0;
  for (size_t i = 0; i < out.segments.size(); ++i) {
    const auto& s = out.segments[i];
    const Line sl = Line::through({double(s[0]), double(s[1])}, {double(s[2]), double(s[3])});
    if (angle_diff_deg(sl.angle_deg(), bl.angle_deg()) > p.collinear_deg) continue;
    if (std::fabs(bl.signed_distance({double(s[0]), double(s[1])})) > p.collinear_px ||
        std::fabs(bl.signed_distance({double(s[2]), double(s[3])})) > p.collinear_px)
      continue;
    if (agr[i] < 0.5) continue;
    out.chosen.push_back(int(i));
    const cv::Point2d a(s[0], s[1]), c(s[2], s[3]);
    for (double t = 0; t <= len[i]; t += 1) pts.push_back(a + (c - a) * (t / std::max(1.0, len[i])));
    w_agree += agr[i] * len[i];
    w += len[i];
  }
  auto fit = fit_line_tls(pts);
  if (!fit) return out;
  out.found = true;
  out.line = *fit;
  out.agreement = w > 0 ? w_agree / w : 0;
  return out;
}

}  // namespace horizon::hsv
