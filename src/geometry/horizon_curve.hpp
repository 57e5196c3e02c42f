// The horizon as a distorting lens draws it: a curve in the raw frame, and the straight line a
// labeller or a line fit across the frame would give for it.
#pragma once

#include "horizon/camera.hpp"
#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace horizon {

// The directions dip_rad below the plane whose up is `up_cam` (unit, camera axes), at `samples`
// azimuths evenly over the circle, projected through the lens model (CameraModel::project_ray).
// The circle starts behind the camera, so the points in view come in order along the curve; where
// the curve leaves or enters the frame its end is found on the border by bisection.
// `curve_px` receives the raw pixels that fall in the frame (it is cleared first; no allocation
// once its capacity holds them). Returns the curve's chord, its total-least-squares line with every
// unit of its length weighing alike (as a fit to the sky's edge pixels does), with the sky on its
// positive side; empty with fewer than two points in the frame.
std::optional<Line> horizon_curve_px(const cv::Vec3d& up_cam, double dip_rad, const CameraModel& cam, int samples,
                                     std::vector<cv::Point2d>& curve_px);

// The unit ray (camera axes) a raw pixel sees, from its undistorted pixel
// (CameraModel::undistort_points), when the lens maps that ray back to within `tolerance_px` of
// the raw pixel; empty for one it cannot (at or behind the lens's plane, or past the radius where
// the model folds, where the inverse lands elsewhere).
std::optional<cv::Vec3d> ray_of_raw_pixel(const CameraModel& cam, cv::Point2d raw_px, cv::Point2d pinhole_px,
                                          double tolerance_px);

// The world's up (unit, camera axes) behind a horizon found on a distorting lens's raw frame: the
// normal of the plane through the camera centre that fits the rays of `boundary_px` best (least
// squares on unit rays: the eigenvector of Σ r·rᵀ with the least eigenvalue), signed so that the
// rays a few pixels along `line_px`'s sky normal lie above it. A plane, not a line of the pinhole,
// because under a fisheye the boundary may lie near or past 90° from the axis, where the pinhole's
// coordinates run off to infinity. Pixels without a ray (CameraModel::project_ray gives them no
// pixel back) are left out. Empty with fewer than `min_rays` rays, or rays that span no plane.
std::optional<cv::Vec3d> horizon_up_from_boundary(const std::vector<cv::Point2d>& boundary_px, const Line& line_px,
                                                  const CameraModel& cam, int min_rays = 8);

}  // namespace horizon
