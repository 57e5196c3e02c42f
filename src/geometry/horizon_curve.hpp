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

}  // namespace horizon
