// The camera model shared by every detection method: intrinsics K, the lens (plumb-bob
// distortion, or an equidistant fisheye), the image size they belong to, and the camera-to-body
// rotation from calibration.
#pragma once

#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <optional>
#include <string>

namespace horizon {

// How a ray at angle θ from the optical axis reaches the image.
enum class LensModel : uint8_t {
  // OpenCV's / ROS plumb_bob (Kalibr radtan): the pinhole r = tan θ with radial k1 k2 k3 and
  // tangential p1 p2 distortion.
  kPlumbBob,
  // OpenCV's cv::fisheye (ROS equidistant, Kalibr pinhole-equi): r = θ_d = θ(1 + k1θ² + k2θ⁴ +
  // k3θ⁶ + k4θ⁸), in units of the focal length; fields of view to 180° and beyond.
  kEquidistant,
};
const char* lens_model_name(LensModel lens);  // "plumb_bob", "equidistant"

// The axes of the IMU frame a Kalibr camchain's T_cam_imu refers to. Horizon's body frame is FRD
// (x forward, y right, z down); ROS and many IMU drivers use FLU (x forward, y left, z up), the
// FRD axes turned 180° about x. Read as the wrong one, roll is off by 180°.
enum class ImuFrame : uint8_t {
  kAuto,  // told from the calibration: a forward camera's image-down axis points along +z in FRD
          // and −z in FLU; a camera mounted so that this says nothing (|z| < 0.5) is an error
  kFrd,
  kFlu,
};
const char* imu_frame_name(ImuFrame frame);  // "auto", "frd", "flu"

// The longest image side a camera file may give, in pixels.
inline constexpr int kMaxImageSide = 100000;

struct CameraModel {
  cv::Size size{0, 0};                    // image size the intrinsics belong to, pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;  // intrinsics, pixels (cx, cy: pixel-centre origin)
  LensModel lens = LensModel::kPlumbBob;
  // plumb_bob: k1 k2 p1 p2 k3; equidistant: k1 k2 k3 k4 and 0.
  std::array<double, 5> dist{0, 0, 0, 0, 0};
  // Rotation taking camera-axis vectors (x right, y down, z forward) to body FRD axes.
  // Default: the camera looks along body x, its x along body y, its y along body z.
  cv::Matx33d R_body_cam = nominal_R_body_cam();
  bool has_calibrated_rotation = false;        // true when R_body_cam came from a calibration file
  ImuFrame imu_frame = ImuFrame::kAuto;        // a Kalibr file's IMU axes, as read (kFrd or kFlu)
  SpectralBand band = SpectralBand::kUnknown;  // the camera file's spectral_band (types.hpp)

  static cv::Matx33d nominal_R_body_cam();

  // Principal point at the image centre, focal length from the horizontal field of view.
  static CameraModel from_hfov(cv::Size size, double hfov_deg);
  // An equidistant fisheye (k = 0) whose image width spans hfov_deg (any value in (0, 360)).
  static CameraModel fisheye_from_hfov(cv::Size size, double hfov_deg);
  // ROS camera_info YAML (plumb_bob, rational_polynomial with k4..k6 = 0, equidistant) or Kalibr
  // camchain YAML (first camera, cam0: pinhole with radtan or equidistant), detected by content.
  // Either may carry `spectral_band: visible|thermal` (at the top, or in cam0 for Kalibr).
  // Other models are refused with an error naming the supported ones. `imu_frame`: the axes of
  // a Kalibr camchain's IMU (ImuFrame); the frame used is in CameraModel::imu_frame.
  static CameraModel from_yaml(const std::string& path, ImuFrame imu_frame = ImuFrame::kAuto);

  // The same camera at another resolution (K scales with the image; distortion does not).
  CameraModel scaled_to(cv::Size new_size) const;

  cv::Matx33d K() const { return {fx, 0, cx, 0, fy, cy, 0, 0, 1}; }
  bool has_distortion() const;  // the image is not the pinhole's (always so for a fisheye)
  double vfov_deg() const;
  double hfov_deg() const;

  // Throws horizon::Error naming `what` when a parameter is NaN, non-positive or out of range.
  void validate(const std::string& what = "camera") const;

  // Remove lens distortion from raw pixel coordinates (result in ideal pixel coordinates of K).
  std::vector<cv::Point2d> undistort_points(const std::vector<cv::Point2d>& raw_px) const;
  // Apply lens distortion to ideal pixel coordinates (the inverse of undistort_points).
  cv::Point2d distort_point(cv::Point2d ideal_px) const;
  // The raw pixel that sees a ray (camera axes, any length; it need not fall in the frame).
  // Empty for a ray at or behind the lens's plane, and for one beyond the radius where the lens
  // model stops growing outward: past it the polynomial folds back and would place the ray on
  // pixels that see other rays.
  std::optional<cv::Point2d> project_ray(const cv::Vec3d& ray_cam) const;

  // Write as ROS camera_info YAML (what `horizon simulate` writes beside its frames), with
  // spectral_band when it is known.
  void write_camera_info(const std::string& path, const std::string& camera_name = "horizon_sim") const;
};

}  // namespace horizon
