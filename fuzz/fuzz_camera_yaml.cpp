// Camera files (ROS camera_info, Kalibr camchain): either a camera that validates and maps points
// to finite places, or horizon::Error naming the file.
#include "fuzz_util.hpp"

#include "horizon/camera.hpp"
#include "horizon/error.hpp"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace horizon;
  const std::string path = fuzz::write_input("camera.yaml", data, size);
  CameraModel cam;
  try {
    cam = CameraModel::from_yaml(path);
  } catch (const Error& e) {
    FUZZ_CHECK(std::string(e.what()).find(path) != std::string::npos);
    return 0;
  }
  FUZZ_CHECK(cam.size.width > 0 && cam.size.height > 0);
  FUZZ_CHECK(std::isfinite(cam.fx) && cam.fx > 0 && std::isfinite(cam.fy) && cam.fy > 0);
  FUZZ_CHECK(std::isfinite(cam.hfov_deg()) && std::isfinite(cam.vfov_deg()));
  // Inside the ring validate() checks, every pixel has a finite ray.
  const double w = cam.size.width - 1, h = cam.size.height - 1;
  const std::vector<cv::Point2d> raw{{0.1 * w, 0.1 * h}, {0.9 * w, 0.1 * h}, {0.5 * w, 0.5 * h},
                                     {0.1 * w, 0.9 * h}, {0.9 * w, 0.9 * h}, {0.5 * w, 0.2 * h}};
  for (const cv::Point2d& p : cam.undistort_points(raw)) FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y));
  try {
    const CameraModel half = cam.scaled_to({std::max(1, cam.size.width / 2), std::max(1, cam.size.height / 2)});
    FUZZ_CHECK(std::isfinite(half.fx) && std::isfinite(half.cx));
  } catch (const Error&) {  // an aspect ratio the halving changes (a 1-pixel side): refused, named
  }
  return 0;
}
