// Roll and pitch from a horizon line (GHLD Section III-E; second paper Section 2.4).
// One implementation shared by every detection method.
#pragma once

#include "horizon/angles.hpp"
#include "horizon/camera.hpp"
#include "horizon/types.hpp"

#include <opencv2/core.hpp>

namespace horizon {

// The exact pinhole model (the default).
// With K and the undistorted line l (homogeneous, sky on the positive side), a ray r = K⁻¹p is
// above the horizon iff r·(Kᵀl) > 0, so the world's up direction in camera axes is
// u = Kᵀl / |Kᵀl|. In body axes up_b = R_body_cam·u, and from R_wb = Rz·Ry(pitch)·Rx(roll),
// up_b = (sin θ, −sin φ cos θ, −cos φ cos θ): pitch = asin(up_b.x), roll = atan2(−up_b.y, −up_b.z).
// With the nominal mounting this is pitch = asin(u_z), roll = atan2(−u_x, −u_y).
Attitude attitude_from_line(const Line& undistorted_line, const CameraModel& camera);

// Up direction in camera axes for a line (unit vector), and its inverse: the line that a
// given attitude produces (used by the simulator and by tests).
cv::Vec3d up_in_camera(const Line& undistorted_line, const CameraModel& camera);
Line line_from_attitude(const Attitude& attitude, const CameraModel& camera);
// Up direction in camera axes for a body attitude.
cv::Vec3d up_in_camera(const Attitude& attitude, const CameraModel& camera);

// The Earth's curvature. From a height h over a sphere of radius R the visible horizon lies below
// the horizontal by the dip δ = acos(R' / (R' + h)). Refraction bends the grazing light along the
// Earth; with the coefficient k (the Earth's radius over the light path's radius of curvature,
// 0.13 in a standard atmosphere) it travels as if straight over a sphere of radius R' = R / (1 − k).
// δ ≈ 0.32° at 100 m, 1.0° at 1000 m, 1.8° at 3000 m (k = 0); with k = 0.13, about 7 % less.
inline constexpr double kEarthRadiusM = 6371000.0;
inline constexpr double kStandardRefraction = 0.13;
// 0 for altitude_m <= 0. Throws horizon::Error for a non-finite altitude or k outside [0, 1).
double horizon_dip_deg(double altitude_m, double refraction_k = kStandardRefraction,
                       double earth_radius_m = kEarthRadiusM);
// The dipped horizon is a cone of directions δ below the horizontal. Near the optical axis's
// azimuth its image is the line whose plane has the normal u' = cos δ·u + sin δ·ŵ, with u the true
// up and ŵ the optical axis made horizontal (unit, camera axes): the horizontal plane tilted by δ
// about the level axis across the view, exact along the view's azimuth.
Line dipped_line_from_attitude(const Attitude& attitude, const CameraModel& camera, double dip_deg);
// The inverse: the attitude behind a visible horizon line seen from the height of dip_deg
// (attitude_from_line when dip_deg = 0).
Attitude attitude_from_dipped_line(const Line& undistorted_line, const CameraModel& camera, double dip_deg);

// Fit the horizon to boundary points after removing lens distortion: the line through the
// undistorted points, with the sky side taken from `line_raw` (what the detector found in raw
// pixels). Returns line_raw unchanged when the camera has no distortion.
Line undistort_line(const Line& line_raw, const std::vector<cv::Point2d>& boundary_raw_px, const CameraModel& camera);

// The paper's model (GHLD III-E, eqs. (4)–(6)), for comparison.
//   roll: θ = atan(k) of y = k·x + b in the image; −θ when the sky centroid is above the line
//         (y1 − k·x1 − b < 0), −θ + sgn(θ)·180 otherwise; ±90 for a vertical line, by eq. (4).
//   pitch ≈ F_A·(S1 − S0/2)/S0, S1 = area on the sky side of the line, S0 = image area,
//         F_A = vertical field of view in degrees. Valid only for small roll (Fig. 8).
// The camera's mounting rotation is not used (the paper assumes aligned axes).
Attitude attitude_paper_model(const Line& line, cv::Point2d sky_centroid_px, cv::Size image_size, double vfov_deg);

// Area of the part of a width × height image on the positive side of `line` (pixels²).
double area_on_positive_side(const Line& line, cv::Size image_size);

// The paper's rectification (7)–(8): decompose the mounting error rotation
// R = Rx(γ)·Ry(α)·Rz(δ) (camera relative to its nominal mounting, in body axes) and subtract:
// roll_r = roll_e − γ, pitch_r ≈ pitch_e − α. attitude_from_line already applies the exact
// rotation; this is for comparison and for users of the paper's model.
struct MountingAngles {
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;  // γ, α, δ
};
MountingAngles mounting_angles_xyz(const cv::Matx33d& R_body_cam);
Attitude rectify_paper(const Attitude& estimated, const MountingAngles& mounting);

// Rotation helpers (right-handed, active): Rx(a) = [[1,0,0],[0,c,−s],[0,s,c]] etc.
cv::Matx33d rot_x(double rad);
cv::Matx33d rot_y(double rad);
cv::Matx33d rot_z(double rad);

}  // namespace horizon
