// One frame from pixels to roll and pitch: a Detector, then the shared geometry.
//
// Thread safety: a Pipeline owns a Detector and a cache of camera models, so one instance serves
// one thread at a time; give each worker thread its own.
#pragma once

#include "horizon/attitude.hpp"
#include "horizon/camera.hpp"
#include "horizon/detector.hpp"

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace horizon {

enum class AttitudeModel : uint8_t {
  kPinhole,  // the exact pinhole model with the calibration (attitude.hpp), the default
  kPaper,    // GHLD eqs. (4)–(6) with the rectification (7)–(8)
};
const char* attitude_model_name(AttitudeModel model);  // "pinhole", "paper"

struct PipelineOptions {
  DetectorOptions detector;
  std::optional<CameraModel> camera;  // a calibration; without one, K comes from hfov_deg per frame size
  double hfov_deg = 73.3;             // IV-A: the paper's camera, 73.3° × 57.5°
  AttitudeModel attitude_model = AttitudeModel::kPinhole;  // which model gives FrameResult::attitude
  // Detect inside the active area (letterbox and pillarbox bars left out, image/active_area.hpp)
  // and report the line and the attitude in the full frame, with the full frame's camera model.
  bool active_area = true;
  // The bars of a video stay put: the area found on one frame is kept for the next frames of the
  // same size while a check of a few lines per side confirms it, and searched for again after
  // this many frames or as soon as the check fails. 1 = searched on every frame.
  int active_area_recheck_frames = 30;
  // The camera's height above the sea or the ground under the horizon, m. When known, the
  // attitude corrects the horizon's dip below the horizontal (horizon_dip_deg in attitude.hpp),
  // which is 0.32° at 100 m and 1.8° at 3000 m. Unset: no correction (dip_deg = 0).
  std::optional<double> altitude_m;
  // A camera with lens distortion (plumb_bob, or any fisheye): detect on the frame remapped to an
  // ideal pinhole (a map built once per frame size), where the horizon is a straight line, so
  // that segmentation, RANSAC and the line fit see it straight. The pinhole keeps the frame's size
  // and principal point, its focal length chosen so that the frame's edges stay in view (at most
  // ±60° from the axis). Where the lens sees more than that view (a fisheye's rim), a frame the
  // view finds no horizon in is searched again on the raw frame, whose rim may hold a thin sky.
  // false: detect on the raw frame only. On the raw frame the horizon is the plane of rays that
  // fits the line's boundary points best (its pitch and roll do not depend on how far off the
  // axis they lie), and the curve that plane draws through the lens.
  bool rectify = true;
  double refraction_k = kStandardRefraction;  // of horizon_dip_deg, in [0, 1)
  void validate() const;                      // throws horizon::Error
};

// has_attitude follows detection.has_horizon. For a candidate line (detection.candidate) the
// attitudes and p1, p2 describe the candidate, and has_attitude stays false.
struct FrameResult {
  Detection detection;
  bool has_attitude = false;
  Attitude attitude;  // from the chosen model (rectified for the camera's mounting)
  Attitude attitude_pinhole;
  Attitude attitude_paper;  // eqs. (4)–(6) with the paper's rectification (7)–(8)
  cv::Point2d p1, p2;       // where the line crosses the image border (input pixels)
  double dip_deg = 0;       // the horizon's dip the attitude was corrected for (0: none)
  // The detector's own 1σ of attitude_pinhole, from the spread of the sky-ground boundary about
  // the line (block jackknife along it): the line's place, not the camera's vibration nor a bias
  // of the edge. has_sigma is false where the boundary is too short to tell, or there is no line.
  bool has_sigma = false;
  double roll_sigma_deg = 0, pitch_sigma_deg = 0;
  // Under lens distortion the horizon is a curve in the frame: points
  // along it from border to border, input pixels (Detection::line is the straight chord through
  // them). Empty otherwise.
  std::vector<cv::Point2d> horizon_px;
  double ms = 0;  // detection + attitude, decoding excluded
};

class Pipeline {
 public:
  explicit Pipeline(PipelineOptions options);
  // `predicted`: the tracker's attitude for this frame, fed back to the detector as a prior line.
  // `format_band`: what the frame's source format tells of its band (image.hpp band_of_image, on
  // the image before to_bgr8), taken where neither the options nor the camera file give one: a
  // single-channel 16-bit frame is then read as a thermal camera's.
  FrameResult process(const cv::Mat& bgr8, const Attitude* predicted = nullptr,
                      SpectralBand format_band = SpectralBand::kUnknown);
  // The same into a caller's FrameResult, whose detection buffers are reused (Detector::detect_into):
  // a sky_mask header kept from the previous frame is overwritten.
  void process_into(const cv::Mat& bgr8, const Attitude* predicted, FrameResult& out,
                    SpectralBand format_band = SpectralBand::kUnknown);
  // The camera model for a frame of this size (the calibrated one scaled, or from hfov).
  const CameraModel& camera_for(cv::Size size);
  // The altitude for the next frames (telemetry), as PipelineOptions::altitude_m; throws
  // horizon::Error for a non-finite value.
  void set_altitude_m(std::optional<double> altitude_m);
  const PipelineOptions& options() const { return options_; }

 private:
  // The ideal pinhole a distorted camera's active area is remapped to, and the map (per frame
  // size and active area).
  struct Rectification {
    CameraModel raw;       // the camera of the active area's raw pixels
    CameraModel ideal;     // the pinhole of its rectified pixels
    cv::Mat map_x, map_y;  // where each ideal pixel lies in the active area (cv::remap's fixed-point maps)
    // The share of the active area's pixels whose rays the rectified view leaves out (a fisheye's
    // periphery past the view's ±60°, or corners a barrel lens bends outward).
    double unseen_share = 0;
  };
  const Rectification& rectification_for(const CameraModel& frame_camera, cv::Rect area);
  cv::Rect active_area_of(const cv::Mat& bgr8);
  // The detectors of one set of options: on the frame or its rectified view, and on a distorting
  // lens's raw frame (made on first use).
  struct Detectors {
    DetectorOptions options;
    std::unique_ptr<Detector> view, raw;
  };
  // The detectors for a frame whose format tells `format_band`: the options' own, or, where
  // they give no band, those of the band the format tells (made on first use).
  Detectors& detectors_for(SpectralBand format_band);
  void detect_in_active_area(Detector& detector, const cv::Mat& bgr8, const Line* prior, Detection& d);
  // The raw frame's active area searched whole; its line replaces `d`'s (returns true) when it
  // has one and `d` has none or a less confident one.
  bool detect_whole_field(Detectors& detectors, const cv::Mat& bgr8, cv::Rect area, Detection& d);
  PipelineOptions options_;
  Detectors detectors_;          // of options_.detector
  Detectors thermal_detectors_;  // with band kThermal, for 16-bit grey frames under an unknown band
  std::map<std::pair<int, int>, CameraModel> cameras_;
  std::map<std::array<int, 6>, Rectification> rectifications_;  // by frame size and active area
  cv::Mat rectified_;                                           // the frame remapped to the ideal pinhole
  Detection whole_field_;                                       // detect_whole_field's detection
  cv::Rect area_;                                               // the active area last found, in frames of area_frame_
  cv::Size area_frame_;
  int area_age_ = 0;  // frames since it was searched for (0: none yet)
};

}  // namespace horizon
