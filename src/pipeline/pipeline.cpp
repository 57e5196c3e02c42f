#include "horizon/pipeline.hpp"

#include "image/active_area.hpp"

#include <chrono>
#include <cmath>

namespace horizon {

const char* attitude_model_name(AttitudeModel m) { return m == AttitudeModel::kPaper ? "paper" : "pinhole"; }

void PipelineOptions::validate() const {
  if (camera) camera->validate("camera model");
  if (!std::isfinite(hfov_deg) || hfov_deg <= 0 || hfov_deg >= 180)
    throw Error("horizontal field of view " + std::to_string(hfov_deg) + ": expected (0, 180) degrees");
  if (altitude_m && !std::isfinite(*altitude_m))
    throw Error("altitude " + std::to_string(*altitude_m) + " m: expected a finite height");
  if (!(refraction_k >= 0 && refraction_k < 1))
    throw Error("refraction coefficient " + std::to_string(refraction_k) + ": expected [0, 1)");
  if (active_area_recheck_frames < 1)
    throw Error("active_area_recheck_frames " + std::to_string(active_area_recheck_frames) + ": expected >= 1");
}

Pipeline::Pipeline(PipelineOptions o) : options_(std::move(o)) {
  options_.validate();
  detector_ = make_detector(options_.detector);
}

void Pipeline::set_altitude_m(std::optional<double> altitude_m) {
  if (altitude_m && !std::isfinite(*altitude_m))
    throw Error("altitude " + std::to_string(*altitude_m) + " m: expected a finite height");
  options_.altitude_m = altitude_m;
}

const CameraModel& Pipeline::camera_for(cv::Size s) {
  const auto key = std::make_pair(s.width, s.height);
  auto it = cameras_.find(key);
  if (it == cameras_.end()) {
    CameraModel c = options_.camera ? options_.camera->scaled_to(s) : CameraModel::from_hfov(s, options_.hfov_deg);
    it = cameras_.emplace(key, c).first;
  }
  return it->second;
}

namespace {
// The detection made in the active area `a`, moved to the full frame's pixels.
void to_full_frame(const cv::Rect& a, Detection& d) {
  const double x0 = a.x, y0 = a.y;
  d.active_area_px = a;
  if (d.line.valid()) d.line = d.line.mapped(1.0, x0, 1.0, y0);
  for (auto& p : d.boundary_px) p += cv::Point2d(x0, y0);
  for (auto& s : d.segments_px) s += cv::Vec4f(float(x0), float(y0), float(x0), float(y0));
  d.sky_centroid_px += cv::Point2d(x0, y0);
}
}  // namespace

// The active area of this frame: the last one while it holds (a folder may mix sources whose
// bars differ, so every frame is checked), else searched for.
cv::Rect Pipeline::active_area_of(const cv::Mat& bgr8) {
  const cv::Rect full(0, 0, bgr8.cols, bgr8.rows);
  if (!options_.active_area || bgr8.empty() || bgr8.type() != CV_8UC3) return full;
  if (area_age_ > 0 && area_age_ < options_.active_area_recheck_frames && area_frame_ == bgr8.size() &&
      active_area_holds(bgr8, area_)) {
    ++area_age_;
    return area_;
  }
  area_ = find_active_area(bgr8);
  area_frame_ = bgr8.size();
  area_age_ = 1;
  return area_;
}

void Pipeline::detect_in_active_area(const cv::Mat& bgr8, const Line* prior, Detection& d) {
  const cv::Rect full(0, 0, bgr8.cols, bgr8.rows);
  const cv::Rect a = active_area_of(bgr8);
  if (a == full) {
    detector_->detect_into(bgr8, prior, d);
    d.active_area_px = cv::Rect();
    return;
  }
  std::optional<Line> prior_in_area;  // the prior in the active area's pixels
  if (prior) prior_in_area = prior->mapped(1.0, -a.x, 1.0, -a.y);
  detector_->detect_into(bgr8(a), prior_in_area ? &*prior_in_area : nullptr, d);
  to_full_frame(a, d);
}

FrameResult Pipeline::process(const cv::Mat& bgr8, const Attitude* predicted) {
  FrameResult r;
  process_into(bgr8, predicted, r);
  return r;
}

void Pipeline::process_into(const cv::Mat& bgr8, const Attitude* predicted, FrameResult& r) {
  const auto t0 = std::chrono::steady_clock::now();
  r.has_attitude = false;
  r.attitude = r.attitude_pinhole = r.attitude_paper = Attitude{};
  r.p1 = r.p2 = cv::Point2d(0, 0);
  r.dip_deg = options_.altitude_m ? horizon_dip_deg(*options_.altitude_m, options_.refraction_k) : 0.0;
  const CameraModel& cam = camera_for(bgr8.size());  // may throw on a mismatched camera file
  Line prior;
  if (predicted) prior = dipped_line_from_attitude(*predicted, cam, r.dip_deg);
  detect_in_active_area(bgr8, predicted && prior.valid() ? &prior : nullptr, r.detection);
  Detection& d = r.detection;
  const bool has_line = d.has_horizon || d.candidate;
  if (has_line && clip_to_image(d.line, bgr8.size(), r.p1, r.p2)) {
    // Lens distortion is removed from the boundary points before the line is fitted.
    const Line ideal = undistort_line(d.line, d.boundary_px, cam);
    r.attitude_pinhole = attitude_from_dipped_line(ideal, cam, r.dip_deg);
    r.attitude_paper = rectify_paper(attitude_paper_model(d.line, d.sky_centroid_px, bgr8.size(), cam.vfov_deg()),
                                     mounting_angles_xyz(cam.R_body_cam));
    r.attitude_paper.pitch_deg -= r.dip_deg;  // the line sits the dip low: the nose reads that much high
    r.attitude = options_.attitude_model == AttitudeModel::kPaper ? r.attitude_paper : r.attitude_pinhole;
    r.has_attitude = d.has_horizon;
  } else if (d.has_horizon) {
    d.has_horizon = false;  // a line that misses the image is no horizon
    d.reason_code = Reason::kLineOutsideImage;
    d.reason = "the fitted line does not cross the image";
  } else {
    d.candidate = false;  // nor a candidate
  }
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace horizon
