#include "horizon/camera.hpp"
#include "horizon/angles.hpp"

#include <yaml-cpp/yaml.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace horizon {

cv::Matx33d CameraModel::nominal_R_body_cam() {
  // Columns are the camera axes in body FRD: cam x → body y, cam y → body z, cam z → body x.
  return {0, 0, 1, 1, 0, 0, 0, 1, 0};
}

CameraModel CameraModel::from_hfov(cv::Size size, double hfov_deg) {
  if (size.width <= 0 || size.height <= 0)
    throw Error("camera from a field of view: image size " + std::to_string(size.width) + "x" +
                std::to_string(size.height) + " must be positive");
  if (!std::isfinite(hfov_deg) || hfov_deg <= 0 || hfov_deg >= 180)
    throw Error("camera from a field of view: horizontal field of view " + std::to_string(hfov_deg) +
                " deg must be in (0, 180)");
  CameraModel c;
  c.size = size;
  c.fx = c.fy = 0.5 * size.width / std::tan(0.5 * deg_to_rad(hfov_deg));
  c.cx = 0.5 * (size.width - 1);
  c.cy = 0.5 * (size.height - 1);
  return c;
}

const char* lens_model_name(LensModel l) {
  switch (l) {
    case LensModel::kPlumbBob: return "plumb_bob";
    case LensModel::kEquidistant: return "equidistant";
  }
  return "unknown";
}

CameraModel CameraModel::fisheye_from_hfov(cv::Size size, double hfov_deg) {
  if (!std::isfinite(hfov_deg) || hfov_deg <= 0 || hfov_deg >= 360)
    throw Error("fisheye camera from a field of view: " + std::to_string(hfov_deg) + " deg must be in (0, 360)");
  CameraModel c = from_hfov(size, 90.0);
  c.lens = LensModel::kEquidistant;
  c.fx = c.fy = 0.5 * size.width / (0.5 * deg_to_rad(hfov_deg));
  return c;
}

namespace {

constexpr const char* kSupportedModels =
    "supported: ROS plumb_bob, rational_polynomial (k4..k6 = 0) and equidistant; Kalibr pinhole with radtan or "
    "equidistant";

// θ_d(θ) of the equidistant model and its inverse by Newton's method (θ_d is monotonic over the
// calibrated range).
double equidistant_theta_d(double t, const std::array<double, 5>& k) {
  const double t2 = t * t;
  return t * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}
double equidistant_theta(double theta_d, const std::array<double, 5>& k) {
  double t = theta_d;
  for (int i = 0; i < 20; ++i) {
    const double t2 = t * t;
    const double d = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
    const double step = (equidistant_theta_d(t, k) - theta_d) / (std::fabs(d) > 1e-9 ? d : 1e-9);
    t -= step;
    if (std::fabs(step) < 1e-12) break;
  }
  return t;
}

std::vector<double> read_numbers(const YAML::Node& n, const std::string& path, const std::string& key) {
  std::vector<double> v;
  YAML::Node seq = n;
  if (n.IsMap() && n["data"]) seq = n["data"];
  if (!seq.IsSequence()) throw Error(path + ": '" + key + "' must be a list of numbers");
  for (const auto& e : seq) {
    if (e.IsSequence()) {
      for (const auto& f : e) v.push_back(f.as<double>());
    } else {
      v.push_back(e.as<double>());
    }
  }
  return v;
}

}  // namespace

namespace {

// ROS camera_info: image_width, image_height, camera_matrix, distortion_model (plumb_bob, or
// rational_polynomial with k4..k6 = 0) and distortion_coefficients.
void read_ros_camera_info(const YAML::Node& root, const std::string& path, CameraModel& c) {
  if (!root["image_width"] || !root["image_height"])
    throw Error(path + ": ROS camera_info needs image_width and image_height");
  c.size = {root["image_width"].as<int>(), root["image_height"].as<int>()};
  const auto K = read_numbers(root["camera_matrix"], path, "camera_matrix");
  if (K.size() != 9) throw Error(path + ": camera_matrix must have 9 numbers, found " + std::to_string(K.size()));
  c.fx = K[0];
  c.cx = K[2];
  c.fy = K[4];
  c.cy = K[5];
  if (!root["distortion_coefficients"]) return;
  const auto d = read_numbers(root["distortion_coefficients"], path, "distortion_coefficients");
  // Coefficients whose model is not named could be a fisheye's read as a pinhole's: refused,
  // unless they are all 0 (no distortion in any model).
  if (!root["distortion_model"] && std::any_of(d.begin(), d.end(), [](double v) { return v != 0; }))
    throw Error(path + ": distortion_coefficients without a distortion_model (" + kSupportedModels + ")");
  const std::string model = root["distortion_model"] ? root["distortion_model"].as<std::string>() : "plumb_bob";
  if (model != "plumb_bob" && model != "rational_polynomial" && model != "equidistant")
    throw Error(path + ": distortion_model '" + model + "' is not supported (" + kSupportedModels + ")");
  if (model == "equidistant") {  // D = [k1, k2, k3, k4], as cv::fisheye takes them
    if (d.size() != 4)
      throw Error(path + ": equidistant needs 4 distortion coefficients, found " + std::to_string(d.size()));
    c.lens = LensModel::kEquidistant;
    for (size_t i = 0; i < 4; ++i) c.dist[i] = d[i];
    return;
  }
  if (model == "rational_polynomial")
    for (size_t i = 5; i < d.size(); ++i)
      if (d[i] != 0) throw Error(path + ": rational_polynomial with k4..k6 ≠ 0 is not supported (expected plumb_bob)");
  for (size_t i = 0; i < std::min<size_t>(5, d.size()); ++i) c.dist[i] = d[i];
}

// Kalibr camchain (cam0, or the camera at the top level): camera_model pinhole, intrinsics,
// resolution, distortion_model radtan with distortion_coeffs, and T_cam_imu.
// R_body_imu for the IMU's axes: identity for FRD, the 180° turn about x for FLU. kAuto reads them
// from where the camera's image-down axis points in the IMU frame.
ImuFrame resolve_imu_frame(const cv::Matx33d& R_imu_cam, ImuFrame asked, const std::string& path) {
  if (asked != ImuFrame::kAuto) return asked;
  const double down_z = (R_imu_cam * cv::Vec3d(0, 1, 0))[2];
  if (down_z > 0.5) return ImuFrame::kFrd;
  if (down_z < -0.5) return ImuFrame::kFlu;
  throw Error(path + ": cannot tell whether T_cam_imu's IMU axes are FRD or FLU (the camera's image-down axis is " +
              std::to_string(down_z) + " along the IMU's z); give the IMU frame (--imu-frame frd|flu)");
}

void read_kalibr_camchain(const YAML::Node& root, const std::string& path, CameraModel& c, ImuFrame imu_frame) {
  const YAML::Node cam = root["cam0"] ? root["cam0"] : root;
  if (!cam["intrinsics"])
    throw Error(path + ": neither ROS camera_info (camera_matrix) nor Kalibr camchain (cam0.intrinsics)");
  const std::string model = cam["camera_model"] ? cam["camera_model"].as<std::string>() : "pinhole";
  if (model != "pinhole")
    throw Error(path + ": Kalibr camera_model '" + model + "' is not supported (" + kSupportedModels + ")");
  const auto in = read_numbers(cam["intrinsics"], path, "intrinsics");
  if (in.size() != 4) throw Error(path + ": Kalibr intrinsics must be [fu, fv, pu, pv]");
  c.fx = in[0];
  c.fy = in[1];
  c.cx = in[2];
  c.cy = in[3];
  if (!cam["resolution"]) throw Error(path + ": Kalibr camchain needs resolution: [width, height]");
  const auto res = read_numbers(cam["resolution"], path, "resolution");
  if (res.size() != 2) throw Error(path + ": resolution must be [width, height]");
  for (double r : res)
    if (!(r >= 1 && r <= kMaxImageSide && r == std::floor(r)))
      throw Error(path + ": resolution must be two whole numbers of pixels in [1, " +
                  std::to_string(int(kMaxImageSide)) + "]");
  c.size = {int(res[0]), int(res[1])};
  if (cam["distortion_coeffs"]) {
    const std::string dm = cam["distortion_model"] ? cam["distortion_model"].as<std::string>() : "radtan";
    if (dm != "radtan" && dm != "equidistant" && dm != "equi")
      throw Error(path + ": Kalibr distortion_model '" + dm + "' is not supported (" + kSupportedModels + ")");
    const auto d = read_numbers(cam["distortion_coeffs"], path, "distortion_coeffs");
    if (dm != "radtan") {  // pinhole-equi: k1..k4
      if (d.size() != 4)
        throw Error(path + ": Kalibr equidistant needs 4 distortion_coeffs, found " + std::to_string(d.size()));
      c.lens = LensModel::kEquidistant;
    }
    for (size_t i = 0; i < std::min<size_t>(4, d.size()); ++i) c.dist[i] = d[i];
  }
  if (cam["T_cam_imu"]) {
    const auto T = read_numbers(cam["T_cam_imu"], path, "T_cam_imu");
    if (T.size() != 16) throw Error(path + ": T_cam_imu must be a 4x4 matrix");
    // p_cam = R_cam_imu·p_imu + t; the body frame is FRD, the IMU's FRD or FLU.
    const cv::Matx33d R_cam_imu(T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10]);
    c.imu_frame = resolve_imu_frame(R_cam_imu.t(), imu_frame, path);
    const cv::Matx33d R_body_imu =
        c.imu_frame == ImuFrame::kFlu ? cv::Matx33d(1, 0, 0, 0, -1, 0, 0, 0, -1) : cv::Matx33d::eye();
    c.R_body_cam = R_body_imu * R_cam_imu.t();
    c.has_calibrated_rotation = true;
  }
}

// The optional key spectral_band (CameraModel::band), in `node`.
SpectralBand read_spectral_band(const YAML::Node& node, const std::string& path) {
  if (!node["spectral_band"]) return SpectralBand::kUnknown;
  const std::string v = node["spectral_band"].as<std::string>();
  for (SpectralBand b : {SpectralBand::kVisible, SpectralBand::kThermal})
    if (v == spectral_band_name(b)) return b;
  throw Error(path + ": spectral_band '" + v + "' is not known (visible, thermal)");
}

}  // namespace

const char* spectral_band_name(SpectralBand b) {
  switch (b) {
    case SpectralBand::kUnknown: return "unknown";
    case SpectralBand::kVisible: return "visible";
    case SpectralBand::kThermal: return "thermal";
  }
  return "unknown";
}

const char* imu_frame_name(ImuFrame f) {
  switch (f) {
    case ImuFrame::kAuto: return "auto";
    case ImuFrame::kFrd: return "frd";
    case ImuFrame::kFlu: return "flu";
  }
  return "unknown";
}

CameraModel CameraModel::from_yaml(const std::string& path, ImuFrame imu_frame) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw Error(path + ": cannot open the camera file");
  } catch (const YAML::Exception& e) { throw Error(path + ": not valid YAML (" + std::string(e.what()) + ")"); }
  CameraModel c;
  try {
    if (root["camera_matrix"]) {
      read_ros_camera_info(root, path, c);
      c.band = read_spectral_band(root, path);
    } else {
      read_kalibr_camchain(root, path, c, imu_frame);
      c.band = read_spectral_band(root["cam0"] ? root["cam0"] : root, path);
    }
  } catch (const YAML::Exception& e) { throw Error(path + ": malformed camera file (" + std::string(e.what()) + ")"); }
  c.validate(path);
  return c;
}

CameraModel CameraModel::scaled_to(cv::Size s) const {
  if (s == size) return *this;
  if (s.width <= 0 || s.height <= 0) throw Error("camera: cannot scale to an empty image");
  const double sx = double(s.width) / size.width, sy = double(s.height) / size.height;
  if (std::fabs(sx / sy - 1.0) > 0.02) {
    throw Error("camera: intrinsics are for " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                " but the image is " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                " (a different aspect ratio: a crop, not a scaling)");
  }
  CameraModel c = *this;
  c.size = s;
  c.fx = fx * sx;
  c.fy = fy * sy;
  c.cx = (cx + 0.5) * sx - 0.5;  // pixel-centre origin
  c.cy = (cy + 0.5) * sy - 0.5;
  return c;
}

bool CameraModel::has_distortion() const {
  if (lens == LensModel::kEquidistant) return true;
  for (double d : dist)
    if (d != 0) return true;
  return false;
}
double CameraModel::vfov_deg() const {
  if (lens == LensModel::kEquidistant) return rad_to_deg(2 * equidistant_theta(0.5 * size.height / fy, dist));
  return rad_to_deg(2 * std::atan(0.5 * size.height / fy));
}
double CameraModel::hfov_deg() const {
  if (lens == LensModel::kEquidistant) return rad_to_deg(2 * equidistant_theta(0.5 * size.width / fx, dist));
  return rad_to_deg(2 * std::atan(0.5 * size.width / fx));
}

namespace {
// Points on the border of the frame's central 80 % (raw pixels), where a lens model is stretched
// the most short of the corners. A real calibration, fitted to points inside the image, may
// turn back in the last corners; one that turns back inside this ring was not fitted to this
// image.
std::vector<cv::Point2d> inner_ring(cv::Size size) {
  std::vector<cv::Point2d> p;
  const double w = 0.8 * (size.width - 1), h = 0.8 * (size.height - 1);
  const double x0 = 0.1 * (size.width - 1), y0 = 0.1 * (size.height - 1);
  for (int i = 0; i <= 8; ++i) {
    const double f = i / 8.0;
    p.insert(p.end(), {{x0 + f * w, y0}, {x0 + f * w, y0 + h}, {x0, y0 + f * h}, {x0 + w, y0 + f * h}});
  }
  return p;
}

// The lens model can be inverted over the frame: each pixel of the inner ring has a ray, and
// distorting that ray gives the pixel back. Coefficients that fold the image over (a radial term
// that turns back, a tangential term larger than the image) have no inverse there. The
// tolerance, 1 % of the diagonal, leaves room for the iterative inverse's slow convergence under
// strong barrel distortion; a fold misses by far more.
bool lens_inverts_over_frame(const CameraModel& c) {
  if (!c.has_distortion()) return true;
  const std::vector<cv::Point2d> raw = inner_ring(c.size);
  const double tolerance_px = std::max(1.0, 0.01 * std::hypot(c.size.width, c.size.height));
  if (c.lens == LensModel::kEquidistant) {  // θ(θ_d) solves θ_d(θ) = r_d: past 90° there is no pinhole ray
    for (const cv::Point2d& p : raw) {
      const double rd = std::hypot((p.x - c.cx) / c.fx, (p.y - c.cy) / c.fy), t = equidistant_theta(rd, c.dist);
      if (!std::isfinite(t) || t < 0 || std::fabs(equidistant_theta_d(t, c.dist) - rd) * c.fx > tolerance_px)
        return false;
    }
    return true;
  }
  const std::vector<cv::Point2d> ideal = c.undistort_points(raw);
  for (size_t i = 0; i < raw.size(); ++i)
    if (!std::isfinite(ideal[i].x) || !std::isfinite(ideal[i].y) ||
        cv::norm(c.distort_point(ideal[i]) - raw[i]) > tolerance_px)
      return false;
  return true;
}
}  // namespace

void CameraModel::validate(const std::string& what) const {
  auto fail = [&](const std::string& m) { throw Error(what + ": " + m); };
  auto num = [](double v) {  // 6 significant digits, so that 1e300 reads as 1e+300
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::string(b);
  };
  if (size.width <= 0 || size.height <= 0)
    fail("image size " + std::to_string(size.width) + "x" + std::to_string(size.height) + " must be positive");
  if (!std::isfinite(fx) || !std::isfinite(fy) || fx <= 0 || fy <= 0)
    fail("focal lengths fx = " + num(fx) + ", fy = " + num(fy) + " must be finite and > 0");
  if (size.width > kMaxImageSide || size.height > kMaxImageSide)
    fail("image size " + std::to_string(size.width) + "x" + std::to_string(size.height) + " exceeds " +
         std::to_string(int(kMaxImageSide)) + " pixels a side");
  // A field of view in (1°, 179°) across each axis (as a pinhole's 2·atan(size / 2f)): outside
  // it the focal length is in the wrong unit or the wrong field.
  const double fov_x = 2 * std::atan(size.width / (2 * fx)) * kDegPerRad,
               fov_y = 2 * std::atan(size.height / (2 * fy)) * kDegPerRad;
  if (!(fov_x > 1 && fov_x < 179 && fov_y > 1 && fov_y < 179))
    fail("focal lengths fx = " + num(fx) + ", fy = " + num(fy) + " give a field of view of " + num(fov_x) + "° x " +
         num(fov_y) + "° for " + std::to_string(size.width) + "x" + std::to_string(size.height) +
         " pixels; it must be within (1°, 179°)");
  if (!std::isfinite(cx) || !std::isfinite(cy)) fail("principal point must be finite");
  // The principal point lies in the image or near it (a decentred or cropped sensor), never
  // more than half the image outside.
  if (cx < -0.5 * size.width || cx > 1.5 * size.width || cy < -0.5 * size.height || cy > 1.5 * size.height)
    fail("principal point (" + num(cx) + ", " + num(cy) + ") lies far outside the " + std::to_string(size.width) + "x" +
         std::to_string(size.height) + " image");
  for (double d : dist)
    if (!std::isfinite(d)) fail("distortion coefficients must be finite");
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(R_body_cam.val[i])) fail("rotation must be finite");
  const cv::Matx33d I = R_body_cam * R_body_cam.t();
  if (cv::norm(I - cv::Matx33d::eye()) > 1e-3 || cv::determinant(R_body_cam) < 0)
    fail("the camera-to-body rotation is not a rotation matrix");
  if (!lens_inverts_over_frame(*this))
    fail(std::string("the ") + lens_model_name(lens) +
         " distortion coefficients cannot be inverted over the image: pixels of its central 80 % have no "
         "ray (the model folds over)");
}

std::vector<cv::Point2d> CameraModel::undistort_points(const std::vector<cv::Point2d>& raw) const {
  if (!has_distortion() || raw.empty()) return raw;
  std::vector<cv::Point2d> out;
  if (lens == LensModel::kEquidistant) {  // θ from θ_d, then the pinhole's tan θ (θ < 90°)
    out.reserve(raw.size());
    for (const auto& p : raw) {
      const double xd = (p.x - cx) / fx, yd = (p.y - cy) / fy, rd = std::hypot(xd, yd);
      const double t = std::min(equidistant_theta(rd, dist), 0.4999 * kPi * 0.999);
      const double s = rd > 1e-12 ? std::tan(t) / rd : 1.0;
      out.emplace_back(fx * xd * s + cx, fy * yd * s + cy);
    }
    return out;
  }
  cv::Mat Km(K()), D(1, 5, CV_64F, const_cast<double*>(dist.data()));
  cv::undistortPoints(raw, out, Km, D, cv::noArray(), Km,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-6));
  return out;
}

cv::Point2d CameraModel::distort_point(cv::Point2d p) const {
  const double x = (p.x - cx) / fx, y = (p.y - cy) / fy;
  if (lens == LensModel::kEquidistant) {
    const double r = std::hypot(x, y);
    const double s = r > 1e-12 ? equidistant_theta_d(std::atan(r), dist) / r : 1.0;
    return {fx * x * s + cx, fy * y * s + cy};
  }
  const double r2 = x * x + y * y;
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {fx * xd + cx, fy * yd + cy};
}

namespace {
// The radial map grows outward over [0, x]: its derivative, a polynomial in the squared radius
// (plumb_bob: 1 + 3k1·r² + 5k2·r⁴ + 7k3·r⁶ in the pinhole radius r; equidistant: 1 + 3k1·θ² + …
// + 9k4·θ⁸ in the angle θ), is positive at evenly spaced radii up to x. A fold starts where the
// derivative first reaches zero.
bool radial_map_grows_to(double x, const std::array<double, 5>& k, bool equidistant) {
  constexpr int kSteps = 16;
  for (int i = 1; i <= kSteps; ++i) {
    const double s = x * x * (double(i) / kSteps) * (double(i) / kSteps);
    const double d = equidistant ? 1 + s * (3 * k[0] + s * (5 * k[1] + s * (7 * k[2] + s * 9 * k[3])))
                                 : 1 + s * (3 * k[0] + s * (5 * k[1] + s * 7 * k[4]));
    if (!(d > 0)) return false;
  }
  return true;
}
}  // namespace

std::optional<cv::Point2d> CameraModel::project_ray(const cv::Vec3d& ray) const {
  const double n = cv::norm(ray);
  if (!(n > 0) || !(ray[2] > 1e-6 * n)) return std::nullopt;
  const double x = ray[0] / ray[2], y = ray[1] / ray[2];
  if (lens == LensModel::kEquidistant) {  // distort_point's map, with θ computed once
    const double r = std::sqrt(x * x + y * y), theta = std::atan(r);
    if (!radial_map_grows_to(theta, dist, true)) return std::nullopt;
    const double s = r > 1e-12 ? equidistant_theta_d(theta, dist) / r : 1.0;
    return cv::Point2d(fx * x * s + cx, fy * y * s + cy);
  }
  if (has_distortion() && !radial_map_grows_to(std::sqrt(x * x + y * y), dist, false)) return std::nullopt;
  return distort_point({fx * x + cx, fy * y + cy});
}

void CameraModel::write_camera_info(const std::string& path, const std::string& name) const {
  std::ofstream f(path);
  if (!f) throw Error(path + ": cannot write the camera file");
  f.precision(12);
  f << "image_width: " << size.width << "\nimage_height: " << size.height << "\ncamera_name: " << name
    << "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << fx << ", 0, " << cx << ", 0, " << fy << ", " << cy
    << ", 0, 0, 1]\ndistortion_model: " << lens_model_name(lens)
    << "\ndistortion_coefficients:\n  rows: 1\n  cols: " << (lens == LensModel::kEquidistant ? 4 : 5) << "\n  data: ["
    << dist[0] << ", " << dist[1] << ", " << dist[2] << ", " << dist[3];
  if (lens != LensModel::kEquidistant) f << ", " << dist[4];
  f << "]\n";
  if (band != SpectralBand::kUnknown) f << "spectral_band: " << spectral_band_name(band) << "\n";
}

}  // namespace horizon
