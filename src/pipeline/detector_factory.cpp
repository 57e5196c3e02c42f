// The methods behind make_detector(): the one place that knows them all.
#include "horizon/detector.hpp"
#include "horizon/ghld.hpp"
#include "horizon/hsv.hpp"

#include <string>

namespace horizon {

const char* method_name(Method m) {
  switch (m) {
    case Method::kGhld: return "ghld";
    case Method::kHsv: return "hsv";
  }
  return "unknown";
}

const char* preset_name(Preset p) {
  switch (p) {
    case Preset::kDefault: return "default";
    case Preset::kPaper: return "paper";
  }
  return "unknown";
}

namespace {
// The preset's processing size unless the options override it (< 0: full resolution).
int processing_side(const DetectorOptions& o, int preset_side) {
  if (o.process_max_side > 0) return o.process_max_side;
  return o.process_max_side < 0 ? 0 : preset_side;
}
}  // namespace

std::unique_ptr<Detector> make_detector(const DetectorOptions& o) {
  if (o.method != Method::kGhld && o.method != Method::kHsv)
    throw Error("detector: unknown method code " + std::to_string(int(o.method)) + " (expected ghld or hsv)");
  if (o.preset != Preset::kDefault && o.preset != Preset::kPaper)
    throw Error("detector: unknown preset code " + std::to_string(int(o.preset)) + " (expected default or paper)");
  const bool paper = o.preset == Preset::kPaper;
  std::unique_ptr<Detector> d;
  if (o.method == Method::kHsv) {
    auto p = paper ? hsv::HsvParams::paper() : hsv::HsvParams::tuned();
    p.process_max_side = processing_side(o, p.process_max_side);
    d = std::make_unique<hsv::HsvDetector>(p);
  } else {
    auto p = paper ? ghld::GhldParams::paper() : ghld::GhldParams::tuned();
    p.process_max_side = processing_side(o, p.process_max_side);
    d = std::make_unique<ghld::GhldDetector>(p);
  }
  if (o.dehaze) d = std::make_unique<hsv::DehazedDetector>(std::move(d), hsv::DehazeParams{});
  return d;
}

}  // namespace horizon
