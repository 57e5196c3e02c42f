#include "horizon/pipeline.hpp"

#include "geometry/horizon_curve.hpp"
#include "geometry/line_fit.hpp"
#include "image/active_area.hpp"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>

namespace horizon {

const char* attitude_model_name(AttitudeModel m) { return m == AttitudeModel::kPaper ? "paper" : "pinhole"; }

namespace {
// The detector's options with the camera file's band where they give none (DetectorOptions::band).
DetectorOptions detector_with_band(const PipelineOptions& o) {
  DetectorOptions d = o.detector;
  if (d.band == SpectralBand::kUnknown && o.camera) d.band = o.camera->band;
  return d;
}
}  // namespace

void PipelineOptions::validate() const {
  if (camera) camera->validate("camera model");
  detector_with_band(*this).validate();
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
  options_.detector = detector_with_band(options_);
  // Without rectification a distorting lens's raw frames reach the detector, and their horizon curves.
  if (options_.camera && options_.camera->has_distortion() && !options_.rectify)
    options_.detector.pinhole_frames = false;
  detectors_.options = options_.detector;
  detectors_.view = make_detector(detectors_.options);
}

Pipeline::Detectors& Pipeline::detectors_for(SpectralBand format_band) {
  // HSV takes no thermal band (DetectorOptions::band), and reads the bright side only.
  if (format_band != SpectralBand::kThermal || options_.detector.band != SpectralBand::kUnknown ||
      options_.detector.method != Method::kGhld)
    return detectors_;
  if (!thermal_detectors_.view) {
    thermal_detectors_.options = options_.detector;
    thermal_detectors_.options.band = SpectralBand::kThermal;
    thermal_detectors_.view = make_detector(thermal_detectors_.options);
  }
  return thermal_detectors_;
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
// An ideal pixel of `ideal` (a pinhole) as the raw pixel of `cam` seeing the same ray.
cv::Point2d ideal_to_raw(const CameraModel& ideal, const CameraModel& cam, cv::Point2d p) {
  const double xn = (p.x - ideal.cx) / ideal.fx, yn = (p.y - ideal.cy) / ideal.fy;
  return cam.distort_point({cam.fx * xn + cam.cx, cam.fy * yn + cam.cy});
}

// The pinhole of a distorted camera's rectified frames: the same size, principal point and
// mounting, square pixels, and the focal length that keeps the midpoints of the frame's edges in
// view, up to ±60° from the axis (a fisheye's rim would leave its centre too few pixels).
CameraModel ideal_pinhole(const CameraModel& cam) {
  const double W = cam.size.width, H = cam.size.height;
  const auto e = cam.undistort_points({{-0.5, cam.cy}, {W - 0.5, cam.cy}, {cam.cx, -0.5}, {cam.cx, H - 0.5}});
  const double kMaxTan = std::tan(60.0 * kRadPerDeg);
  const double nx = std::min(kMaxTan, std::max(std::fabs(e[0].x - cam.cx), std::fabs(e[1].x - cam.cx)) / cam.fx);
  const double ny = std::min(kMaxTan, std::max(std::fabs(e[2].y - cam.cy), std::fabs(e[3].y - cam.cy)) / cam.fy);
  CameraModel ideal = cam;
  ideal.lens = LensModel::kPlumbBob;
  ideal.dist = {0, 0, 0, 0, 0};
  ideal.fx = ideal.fy = std::min(std::max(cam.cx + 0.5, W - 0.5 - cam.cx) / std::max(nx, 1e-3),
                                 std::max(cam.cy + 0.5, H - 0.5 - cam.cy) / std::max(ny, 1e-3));
  return ideal;
}

constexpr int kCurveSamples = 180;  // the horizon curve's samples: one every 2° of azimuth

// A detection on the rectified frame (ideal pixels) moved to the input frame: its points, and the
// line as the curve it is there (FrameResult::horizon_px) with its chord and border crossings.
// The curve is the line's plane of rays traced through the lens across the whole frame, beyond
// the rectified view's ±60° where a fisheye still sees: a label drawn on the frame, or a line fit
// across it, spans all of the horizon in view.
void rectified_to_raw(const CameraModel& ideal, const CameraModel& cam, FrameResult& r) {
  Detection& d = r.detection;
  const auto raw = [&](cv::Point2d p) { return ideal_to_raw(ideal, cam, p); };
  if (const auto chord = horizon_curve_px(up_in_camera(d.line, ideal), 0.0, cam, kCurveSamples, r.horizon_px)) {
    d.line = *chord;
  } else {  // the lens model maps too little of the plane into the frame: the rectified view's stretch
    r.horizon_px = {raw(r.p1), raw(r.p2)};
    if (const auto l = fit_line_tls(r.horizon_px)) {
      const cv::Point2d mid = 0.5 * (r.p1 + r.p2), toward_sky = raw(mid + cv::Point2d(d.line.a, d.line.b)) - raw(mid);
      d.line = l->a * toward_sky.x + l->b * toward_sky.y >= 0 ? *l : l->flipped();
    }
  }
  r.p1 = r.horizon_px.front();
  r.p2 = r.horizon_px.back();
  for (auto& p : d.boundary_px) p = raw(p);
  for (auto& s : d.segments_px) {
    const cv::Point2d u = raw({s[0], s[1]}), v = raw({s[2], s[3]});
    s = cv::Vec4f(float(u.x), float(u.y), float(v.x), float(v.y));
  }
  d.sky_centroid_px = raw(d.sky_centroid_px);
}

// The line, in the pinhole pixels of the camera's K, that the attitude of a detection on the raw
// frame of a distorting lens is taken from: that of the plane of rays fitting its boundary best
// (`up` receives the plane's up), else the line through its undistorted boundary points. Without
// distortion, the detector's line.
Line raw_lens_line(const CameraModel& cam, const Detection& d, std::optional<cv::Vec3d>& up) {
  up.reset();
  if (!cam.has_distortion()) return d.line;
  const std::optional<cv::Vec3d> u = horizon_up_from_boundary(d.boundary_px, d.line, cam);
  const cv::Vec3d l = u ? cam.K().inv().t() * (*u) : cv::Vec3d(0, 0, 0);  // r = K⁻¹p above iff pᵀK⁻ᵀu > 0
  const double n = std::hypot(l[0], l[1]);
  if (!(n > 1e-12)) return undistort_line(d.line, d.boundary_px, cam);  // no plane, or one at infinity
  up = u;
  return {l[0] / n, l[1] / n, l[2] / n};
}

// The camera of a part of the frame: the same lens and mounting, its principal point in the
// part's pixels.
CameraModel cropped_camera(CameraModel cam, cv::Rect part) {
  cam.size = part.size();
  cam.cx -= part.x;
  cam.cy -= part.y;
  return cam;
}

// The line of a raw-frame detection moved onto the curve its plane (up, camera axes) draws
// through the lens, over the detection's active area (the bars see nothing): the curve, its chord
// and its border crossings, in the frame's pixels.
void raw_lens_curve(const cv::Vec3d& up, const CameraModel& cam, FrameResult& r) {
  const cv::Rect a = r.detection.active_area_px;  // empty: the whole frame
  const auto chord = horizon_curve_px(up, 0.0, a.empty() ? cam : cropped_camera(cam, a), kCurveSamples, r.horizon_px);
  if (!chord) {
    r.horizon_px.clear();
    return;
  }
  const cv::Point2d o(a.x, a.y);
  for (auto& p : r.horizon_px) p += o;
  r.detection.line = chord->mapped(1.0, o.x, 1.0, o.y);
  r.p1 = r.horizon_px.front();
  r.p2 = r.horizon_px.back();
}

// The share of `cam`'s pixels (sampled every 4 px) whose rays the pinhole `ideal` (same axes)
// does not see: rays at or behind its plane, or imaged off its frame.
double unseen_share(const CameraModel& ideal, const CameraModel& cam) {
  std::vector<cv::Point2d> raw;
  for (int y = 0; y < cam.size.height; y += 4)
    for (int x = 0; x < cam.size.width; x += 4) raw.emplace_back(x, y);
  if (raw.empty()) return 0.0;
  const std::vector<cv::Point2d> pin = cam.undistort_points(raw);
  int unseen = 0;
  for (size_t i = 0; i < raw.size(); ++i) {
    const auto ray = ray_of_raw_pixel(cam, raw[i], pin[i], 1.0);  // none: the pixel sees no ray
    if (!ray) {
      ++unseen;
      continue;
    }
    const cv::Point2d q(ideal.fx * (*ray)[0] / (*ray)[2] + ideal.cx, ideal.fy * (*ray)[1] / (*ray)[2] + ideal.cy);
    unseen += q.x < -0.5 || q.y < -0.5 || q.x > ideal.size.width - 0.5 || q.y > ideal.size.height - 0.5;
  }
  return double(unseen) / double(raw.size());
}

// The detection made in the active area `a`, moved to the full frame's pixels.
void to_full_frame(const cv::Rect& a, Detection& d) {
  const double x0 = a.x, y0 = a.y;
  d.active_area_px = a;
  if (d.line.valid()) d.line = d.line.mapped(1.0, x0, 1.0, y0);
  for (auto& p : d.boundary_px) p += cv::Point2d(x0, y0);
  for (auto& s : d.segments_px) s += cv::Vec4f(float(x0), float(y0), float(x0), float(y0));
  d.sky_centroid_px += cv::Point2d(x0, y0);
}

// A result found in the active area `a` of a frame of `frame_size`, moved to the frame's pixels.
void area_to_full_frame(const cv::Rect& a, cv::Size frame_size, FrameResult& r) {
  if (a == cv::Rect({0, 0}, frame_size)) {
    r.detection.active_area_px = cv::Rect();
    return;
  }
  to_full_frame(a, r.detection);
  if (r.horizon_px.empty()) return;  // no line crossed the area
  const cv::Point2d o(a.x, a.y);
  r.p1 += o;
  r.p2 += o;
  for (auto& p : r.horizon_px) p += o;
}

}  // namespace

const Pipeline::Rectification& Pipeline::rectification_for(const CameraModel& frame_cam, cv::Rect area) {
  const std::array<int, 6> key{frame_cam.size.width, frame_cam.size.height, area.x, area.y, area.width, area.height};
  auto it = rectifications_.find(key);
  if (it != rectifications_.end()) return it->second;
  constexpr size_t kMaxKept = 8;  // a folder of mixed sources: keep the memory bounded
  if (rectifications_.size() >= kMaxKept) rectifications_.clear();
  Rectification rc;
  rc.raw = cropped_camera(frame_cam, area);
  const CameraModel& cam = rc.raw;
  rc.ideal = ideal_pinhole(cam);
  rc.map_x.create(cam.size, CV_32F);
  rc.map_y.create(cam.size, CV_32F);
  for (int y = 0; y < cam.size.height; ++y)
    for (int x = 0; x < cam.size.width; ++x) {
      const cv::Point2d q = ideal_to_raw(rc.ideal, cam, {double(x), double(y)});
      rc.map_x.at<float>(y, x) = float(q.x);
      rc.map_y.at<float>(y, x) = float(q.y);
    }
  cv::convertMaps(rc.map_x.clone(), rc.map_y.clone(), rc.map_x, rc.map_y, CV_16SC2);  // fixed point: faster remap
  rc.unseen_share = unseen_share(rc.ideal, cam);
  return rectifications_.emplace(key, std::move(rc)).first->second;
}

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

void Pipeline::detect_in_active_area(Detector& detector, const cv::Mat& bgr8, const Line* prior, Detection& d) {
  const cv::Rect full(0, 0, bgr8.cols, bgr8.rows);
  const cv::Rect a = active_area_of(bgr8);
  if (a == full) {
    detector.detect_into(bgr8, prior, d);
    d.active_area_px = cv::Rect();
    return;
  }
  std::optional<Line> prior_in_area;  // the prior in the active area's pixels
  if (prior) prior_in_area = prior->mapped(1.0, -a.x, 1.0, -a.y);
  detector.detect_into(bgr8(a), prior_in_area ? &*prior_in_area : nullptr, d);
  to_full_frame(a, d);
}

namespace {
// The attitude of `line` turned by `turn_rad` about `pivot` and moved `shift_px` along its normal.
Attitude attitude_of_moved_line(const Line& line, cv::Point2d pivot, double turn_rad, double shift_px,
                                const CameraModel& cam, double dip_deg) {
  const cv::Point2d normal(line.a, line.b);
  Line moved = Line::from_angle_point(line.angle_deg() * kRadPerDeg + turn_rad, pivot + shift_px * normal);
  moved = moved.oriented_toward(pivot + (shift_px + 1.0) * normal);
  return attitude_from_dipped_line(moved, cam, dip_deg);
}

// FrameResult::roll_sigma_deg: the line's angle and offset σ (uncorrelated at the boundary's
// centroid) carried to the attitude by finite differences, and added in quadrature.
void attitude_sigma(const Line& ideal, const CameraModel& cam, FrameResult& r) {
  const Detection& d = r.detection;
  const LineFitSigma s = line_fit_sigma(d.boundary_px, d.line);
  if (!s.valid) return;
  const cv::Point2d pivot = s.centre_px - ideal.signed_distance(s.centre_px) * cv::Point2d(ideal.a, ideal.b);
  const Attitude& a0 = r.attitude_pinhole;
  const Attitude by_angle = attitude_of_moved_line(ideal, pivot, s.angle_rad, 0, cam, r.dip_deg);
  const Attitude by_offset = attitude_of_moved_line(ideal, pivot, 0, s.offset_px, cam, r.dip_deg);
  r.roll_sigma_deg =
      std::hypot(wrap_deg_180(by_angle.roll_deg - a0.roll_deg), wrap_deg_180(by_offset.roll_deg - a0.roll_deg));
  r.pitch_sigma_deg = std::hypot(by_angle.pitch_deg - a0.pitch_deg, by_offset.pitch_deg - a0.pitch_deg);
  r.has_sigma = std::isfinite(r.roll_sigma_deg) && std::isfinite(r.pitch_sigma_deg);
  if (!r.has_sigma) r.roll_sigma_deg = r.pitch_sigma_deg = 0;
}
}  // namespace

FrameResult Pipeline::process(const cv::Mat& bgr8, const Attitude* predicted, SpectralBand format_band) {
  FrameResult r;
  process_into(bgr8, predicted, r, format_band);
  return r;
}

// The share of the raw frame a rectified view may leave unseen before a frame it finds no horizon
// in is searched whole: a thin sky takes 2 % of the frame, and may lie all in the unseen part.
constexpr double kMaxUnseenShare = 0.02;
// The calibrated confidence of a line the rectified view stands behind firmly. A weaker line may
// be a patch of the ground standing in for the sky the view does not see (a bright field, one
// under an OSD's text), so the raw frame is searched whole then too, and the more confident line
// kept.
constexpr double kFirmConfidence = 0.9;

bool Pipeline::detect_whole_field(Detectors& detectors, const cv::Mat& bgr8, cv::Rect area, Detection& d) {
  if (!detectors.raw) {  // the raw frame's horizon curves: its own detector, told so
    DetectorOptions raw = detectors.options;
    raw.pinhole_frames = false;
    detectors.raw = make_detector(raw);
  }
  detectors.raw->detect_into(bgr8(area), nullptr, whole_field_);
  if (!whole_field_.has_horizon || (d.has_horizon && whole_field_.confidence <= d.confidence)) return false;
  if (area == cv::Rect(0, 0, bgr8.cols, bgr8.rows))
    whole_field_.active_area_px = cv::Rect();
  else
    to_full_frame(area, whole_field_);
  std::swap(d, whole_field_);
  return true;
}

void Pipeline::process_into(const cv::Mat& bgr8, const Attitude* predicted, FrameResult& r, SpectralBand format_band) {
  const auto t0 = std::chrono::steady_clock::now();
  r.has_attitude = false;
  r.attitude = r.attitude_pinhole = r.attitude_paper = Attitude{};
  r.p1 = r.p2 = cv::Point2d(0, 0);
  r.horizon_px.clear();
  r.has_sigma = false;
  r.roll_sigma_deg = r.pitch_sigma_deg = 0;
  r.dip_deg = options_.altitude_m ? horizon_dip_deg(*options_.altitude_m, options_.refraction_k) : 0.0;
  const CameraModel& cam = camera_for(bgr8.size());  // may throw on a mismatched camera file
  // Under distortion, detection runs on the active area remapped to an ideal pinhole. The area is
  // found in the raw frame, where a recorder's bars are straight; the lens bends their edges.
  const bool rectify = options_.rectify && cam.has_distortion();
  const cv::Rect area = rectify ? active_area_of(bgr8) : cv::Rect();
  const Rectification* rect = rectify ? &rectification_for(cam, area) : nullptr;
  if (rect) cv::remap(bgr8(area), rectified_, rect->map_x, rect->map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  Line prior;
  if (predicted) prior = dipped_line_from_attitude(*predicted, rect ? rect->ideal : cam, r.dip_deg);
  const Line* prior_or_null = predicted && prior.valid() ? &prior : nullptr;
  Detection& d = r.detection;
  bool on_view = rect != nullptr;  // the detection is in the rectified view's pixels (else the frame's)
  Detectors& detectors = detectors_for(format_band);
  if (rect)
    detectors.view->detect_into(rectified_, prior_or_null, d);
  else
    detect_in_active_area(*detectors.view, bgr8, prior_or_null, d);
  // A fisheye's rim past the view may hold the only sky: the raw frame is searched whole when the
  // view has no line it stands behind firmly, and its line taken where it is more confident.
  if (rect && (!d.has_horizon || d.confidence < kFirmConfidence) && rect->unseen_share > kMaxUnseenShare &&
      detect_whole_field(detectors, bgr8, area, d))
    on_view = false;
  const cv::Mat& frame = on_view ? rectified_ : bgr8;
  const CameraModel& det_cam = on_view ? rect->ideal : cam;
  const bool has_line = d.has_horizon || d.candidate;
  if (has_line && clip_to_image(d.line, frame.size(), r.p1, r.p2)) {
    std::optional<cv::Vec3d> up;  // the plane's up, for a detection on a distorting lens's raw frame
    const Line ideal = on_view ? d.line : raw_lens_line(cam, d, up);
    r.attitude_pinhole = attitude_from_dipped_line(ideal, det_cam, r.dip_deg);
    attitude_sigma(ideal, det_cam, r);
    r.attitude_paper = rectify_paper(attitude_paper_model(d.line, d.sky_centroid_px, frame.size(), det_cam.vfov_deg()),
                                     mounting_angles_xyz(cam.R_body_cam));
    r.attitude_paper.pitch_deg -= r.dip_deg;  // the line sits the dip low: the nose reads that much high
    r.attitude = options_.attitude_model == AttitudeModel::kPaper ? r.attitude_paper : r.attitude_pinhole;
    r.has_attitude = d.has_horizon;
    if (on_view) rectified_to_raw(rect->ideal, rect->raw, r);
    if (up) raw_lens_curve(*up, cam, r);
  } else if (d.has_horizon) {
    d.has_horizon = false;  // a line that misses the image is no horizon
    d.reason_code = Reason::kLineOutsideImage;
    d.reason = "the fitted line does not cross the image";
  } else {
    d.candidate = false;  // nor a candidate
  }
  if (on_view) area_to_full_frame(area, bgr8.size(), r);
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace horizon
