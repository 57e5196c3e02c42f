// The methods behind make_detector(): one place that knows them all.
#include "ghld/detector.hpp"
#include "hsv/detector.hpp"
#include "geometry/line_fit.hpp"

#include <cmath>

#include <algorithm>

namespace horizon {

void DetectorOptions::validate() const {
  const auto ms = detector_methods();
  if (std::find(ms.begin(), ms.end(), method) == ms.end())
    throw Error("detector: unknown method '" + method + "' (expected ghld or hsv)");
  const auto ps = detector_presets();
  if (std::find(ps.begin(), ps.end(), preset) == ps.end())
    throw Error("detector: unknown preset '" + preset + "' (expected default or paper)");
}

bool agrees_with_prior(const Line& d, const Line& p, cv::Size s, double max_angle_deg, double max_offset_fraction) {
  if (angle_diff_deg(d.angle_deg(), p.angle_deg()) > max_angle_deg) return false;
  const cv::Point2d c(0.5 * (s.width - 1), 0.5 * (s.height - 1));
  // Same sky side: the normals point the same way.
  if (d.a * p.a + d.b * p.b <= 0) return false;
  // Offset between the lines at the image centre, along the prior's normal.
  return std::fabs(d.signed_distance(c) - p.signed_distance(c)) <= max_offset_fraction * s.height;
}

std::vector<std::string> detector_methods() { return {"ghld", "hsv"}; }
std::vector<std::string> detector_presets() { return {"default", "paper"}; }

std::unique_ptr<Detector> make_detector(const DetectorOptions& o) {
  o.validate();
  const bool paper = o.preset == "paper";
  auto side = [&](int preset_side) { return o.process_max_side > 0 ? o.process_max_side : (o.process_max_side < 0 ? 0 : preset_side); };
  std::unique_ptr<Detector> d;
  if (o.method == "hsv") {
    auto p = paper ? hsv::HsvParams::paper() : hsv::HsvParams::tuned();
    p.process_max_side = side(p.process_max_side);
    d = std::make_unique<hsv::HsvDetector>(p);
  } else {
    auto p = paper ? ghld::GhldParams::paper() : ghld::GhldParams::tuned();
    p.process_max_side = side(p.process_max_side);
    d = std::make_unique<ghld::GhldDetector>(p);
  }
  if (o.dehaze) d = std::make_unique<hsv::DehazedDetector>(std::move(d), hsv::DehazeParams{});
  return d;
}

}  // namespace horizon
