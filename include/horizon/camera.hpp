// The camera model shared by every detection method: intrinsics K, plumb-bob distortion,
// the image size they belong to, and the camera-to-body rotation from calibration.
#pragma once

#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <string>

namespace horizon {

struct CameraModel {
  cv::Size size{0, 0};                        // image size the intrinsics belong to, pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;      // pinhole intrinsics, pixels (cx, cy: pixel-centre origin)
  std::array<double, 5> dist{0, 0, 0, 0, 0};  // plumb_bob k1 k2 p1 p2 k3
  // Rotation taking camera-axis vectors (x right, y down, z forward) to body FRD axes.
  // Default: the camera looks along body x, its x along body y, its y along body z.
  cv::Matx33d R_body_cam = nominal_R_body_cam();
  bool has_calibrated_rotation = false;  // true when R_body_cam came from a calibration file

  static cv::Matx33d nominal_R_body_cam();

  // Principal point at the image centre, focal length from the horizontal field of view.
  static CameraModel from_hfov(cv::Size size, double hfov_deg);
  // ROS camera_info YAML or Kalibr camchain YAML (first camera, cam0), detected by content.
  static CameraModel from_yaml(const std::string& path);

  // The same camera at another resolution (K scales with the image; distortion does not).
  CameraModel scaled_to(cv::Size new_size) const;

  cv::Matx33d K() const { return {fx, 0, cx, 0, fy, cy, 0, 0, 1}; }
  bool has_distortion() const;
  double vfov_deg() const;
  double hfov_deg() const;

  // Throws horizon::Error naming `what` when a parameter is NaN, non-positive or out of range.
  void validate(const std::string& what = "camera") const;

  // Remove lens distortion from raw pixel coordinates (result in ideal pixel coordinates of K).
  std::vector<cv::Point2d> undistort_points(const std::vector<cv::Point2d>& raw_px) const;
  // Apply lens distortion to ideal pixel coordinates (the inverse of undistort_points).
  cv::Point2d distort_point(cv::Point2d ideal_px) const;

  // Write as ROS camera_info YAML (what `horizon simulate` writes beside its frames).
  void write_camera_info(const std::string& path, const std::string& camera_name = "horizon_sim") const;
};

}  // namespace horizon
