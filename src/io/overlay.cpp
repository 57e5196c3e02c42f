#include "horizon/overlay.hpp"

#include <opencv2/imgproc.hpp>

#include <cstdio>

namespace horizon {

cv::Mat draw_overlay(const cv::Mat& bgr, const FrameResult& r, const std::string& caption) {
  cv::Mat out = bgr.clone();
  const Detection& d = r.detection;
  const double scale = std::max(1.0, std::max(bgr.cols, bgr.rows) / 480.0);
  const int thick = std::max(1, int(std::lround(2 * scale)));
  for (auto& p : d.boundary_px) {
    const cv::Point q(int(std::lround(p.x)), int(std::lround(p.y)));
    if (q.x >= 0 && q.y >= 0 && q.x < out.cols && q.y < out.rows) out.at<cv::Vec3b>(q) = {0, 255, 255};
  }
  for (auto& s : d.segments_px)
    cv::line(out, {int(s[0]), int(s[1])}, {int(s[2]), int(s[3])}, {255, 0, 255}, thick, cv::LINE_AA);
  char text[160];
  const bool horizon = d.has_horizon && r.has_attitude;
  if (horizon || d.candidate) {  // a candidate under min_confidence in orange
    const cv::Scalar colour = horizon ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 140, 255);
    if (r.horizon_px.size() >= 2) {  // the curve a distorting lens makes of it
      std::vector<cv::Point> curve;
      for (const auto& p : r.horizon_px) curve.emplace_back(int(std::lround(p.x)), int(std::lround(p.y)));
      cv::polylines(out, curve, false, colour, thick, cv::LINE_AA);
    } else {
      cv::line(out, cv::Point(int(std::lround(r.p1.x)), int(std::lround(r.p1.y))),
               cv::Point(int(std::lround(r.p2.x)), int(std::lround(r.p2.y))), colour, thick, cv::LINE_AA);
    }
    // A tick toward the sky.
    const cv::Point2d mid = 0.5 * (r.p1 + r.p2);
    const cv::Point2d tip = mid + 20 * scale * cv::Point2d(d.line.a, d.line.b);
    cv::arrowedLine(out, cv::Point(int(mid.x), int(mid.y)), cv::Point(int(tip.x), int(tip.y)), colour, thick);
  }
  if (horizon) {
    std::snprintf(text, sizeof text, "roll %.1f  pitch %.1f  conf %.2f", r.attitude.roll_deg, r.attitude.pitch_deg,
                  d.confidence);
  } else {
    std::snprintf(text, sizeof text, "no horizon: %s", d.reason.c_str());
  }
  const double fs = 0.45 * scale;
  cv::putText(out, text, {6, int(18 * scale)}, cv::FONT_HERSHEY_SIMPLEX, fs, {0, 0, 0}, thick + 2, cv::LINE_AA);
  cv::putText(out, text, {6, int(18 * scale)}, cv::FONT_HERSHEY_SIMPLEX, fs, {255, 255, 255}, thick, cv::LINE_AA);
  if (!caption.empty()) {
    cv::putText(out, caption, {6, out.rows - int(8 * scale)}, cv::FONT_HERSHEY_SIMPLEX, fs, {0, 0, 0}, thick + 2,
                cv::LINE_AA);
    cv::putText(out, caption, {6, out.rows - int(8 * scale)}, cv::FONT_HERSHEY_SIMPLEX, fs, {255, 255, 255}, thick,
                cv::LINE_AA);
  }
  return out;
}

void draw_legend(cv::Mat& out) {
  const double scale = std::max(1.0, std::max(out.cols, out.rows) / 480.0);
  const double fs = 0.4 * scale;
  const int thick = std::max(1, int(std::lround(scale))), row = int(16 * scale), w = int(112 * scale);
  const std::pair<const char*, cv::Scalar> keys[] = {{"horizon", {0, 255, 0}},
                                                     {"candidate", {0, 140, 255}},
                                                     {"LSD segments", {255, 0, 255}},
                                                     {"sky boundary", {0, 255, 255}}};
  int y = int(8 * scale);
  for (const auto& [name, colour] : keys) {
    const int x = out.cols - w;
    if (x < 0) return;
    cv::line(out, {x, y + row / 2}, {x + int(14 * scale), y + row / 2}, colour, 2 * thick, cv::LINE_AA);
    cv::putText(out, name, {x + int(20 * scale), y + int(row * 0.8)}, cv::FONT_HERSHEY_SIMPLEX, fs, {0, 0, 0},
                thick + 2, cv::LINE_AA);
    cv::putText(out, name, {x + int(20 * scale), y + int(row * 0.8)}, cv::FONT_HERSHEY_SIMPLEX, fs, {255, 255, 255},
                thick, cv::LINE_AA);
    y += row;
  }
}

}  // namespace horizon
