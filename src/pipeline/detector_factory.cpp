// The methods behind make_detector(): the one place that knows them all.
#include "horizon/detector.hpp"
#include "horizon/ghld.hpp"
#include "horizon/hsv.hpp"

#include <cmath>
#include <cstdio>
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

const char* sky_polarity_name(SkyPolarity p) {
  switch (p) {
    case SkyPolarity::kAuto: return "auto";
    case SkyPolarity::kBright: return "bright";
    case SkyPolarity::kDark: return "dark";
  }
  return "unknown";
}

void DetectorOptions::validate() const {
  if (method != Method::kGhld && method != Method::kHsv)
    throw Error("detector: unknown method code " + std::to_string(int(method)) + " (expected ghld or hsv)");
  if (preset != Preset::kDefault && preset != Preset::kPaper)
    throw Error("detector: unknown preset code " + std::to_string(int(preset)) + " (expected default or paper)");
  if (!(min_confidence <= 1) || (min_confidence < 0 && min_confidence != kPresetMinConfidence))
    throw Error("detector: min_confidence " + std::to_string(min_confidence) +
                " is outside [0, 1] (or -1 for the preset's own)");
  if (sky_polarity && *sky_polarity != SkyPolarity::kAuto && *sky_polarity != SkyPolarity::kBright &&
      *sky_polarity != SkyPolarity::kDark)
    throw Error("detector: unknown sky polarity code " + std::to_string(int(*sky_polarity)) +
                " (expected auto, bright or dark)");
  if (band != SpectralBand::kUnknown && band != SpectralBand::kVisible && band != SpectralBand::kThermal)
    throw Error("detector: unknown spectral band code " + std::to_string(int(band)) +
                " (expected unknown, visible or thermal)");
  if (method == Method::kHsv && band == SpectralBand::kThermal)
    throw Error(
        "detector: the hsv method takes the sky as the bright side; a thermal camera's sky is the dark side "
        "(spectral_band thermal) and needs --method ghld");
  if (method == Method::kHsv && sky_polarity && *sky_polarity != SkyPolarity::kBright)
    throw Error(std::string("detector: the hsv method takes the sky as the bright side; sky polarity ") +
                sky_polarity_name(*sky_polarity) + " needs --method ghld");
}

void Detector::set_min_confidence(double c) {
  if (!(c >= 0 && c <= 1)) throw Error("detector: min_confidence " + std::to_string(c) + " is outside [0, 1]");
  min_confidence_ = c;
}

void Detector::detect_into(const cv::Mat& bgr8, const Line* prior, Detection& out) {
  out.candidate = false;
  detect_line(bgr8, prior, out);  // may give back a line it does not stand behind as a candidate
  if (!out.has_horizon || out.confidence >= min_confidence_) return;
  out.has_horizon = false;
  out.candidate = true;
  out.reason_code = Reason::kLowConfidence;
  char why[64];
  // The confidence rounded down and the threshold up, so that a confidence just under the
  // threshold never reads as reaching it.
  std::snprintf(why, sizeof why, "low confidence %.2f < %.2f", std::floor(100.0 * out.confidence) / 100.0,
                std::ceil(100.0 * min_confidence_ - 1e-9) / 100.0);
  out.reason = why;  // reuses the string's capacity
}

namespace {
// The preset's processing size unless the options override it (< 0: full resolution).
int processing_side(const DetectorOptions& o, int preset_side) {
  if (o.process_max_side > 0) return o.process_max_side;
  return o.process_max_side < 0 ? 0 : preset_side;
}
}  // namespace

std::unique_ptr<Detector> make_detector(const DetectorOptions& o) {
  o.validate();
  const bool paper = o.preset == Preset::kPaper;
  std::unique_ptr<Detector> d;
  if (o.method == Method::kHsv) {
    auto p = paper ? hsv::HsvParams::paper() : hsv::HsvParams::tuned();
    p.process_max_side = processing_side(o, p.process_max_side);
    d = std::make_unique<hsv::HsvDetector>(p);
  } else {
    auto p = paper ? ghld::GhldParams::paper() : ghld::GhldParams::tuned();
    p.process_max_side = processing_side(o, p.process_max_side);
    if (o.sky_polarity) p.sky_polarity = *o.sky_polarity;
    p.band = o.band;
    p.sky_beyond.enabled = p.sky_beyond.enabled && o.pinhole_frames;
    if (o.dehaze) {
      // The confidence model was fitted on frames as cameras give them; a dehazed frame's
      // evidence has another distribution, so the raw product is given and every line reported.
      p.confidence.calibrated = false;
      p.min_confidence = 0.0;
      // Retinex has already stretched the frame's lightness; a gain on its output amplifies its
      // halos and noise.
      p.exposure.dark_level = 0.0;
      p.auto_dehaze = false;  // every frame is dehazed already
      // Retinex's halos spread the edge's points on both sides, which the skyline's floor would
      // read as the horizon showing between clutter.
      p.edges.floor_quantile = 0.0;
    }
    d = std::make_unique<ghld::GhldDetector>(p);
  }
  if (o.dehaze) d = std::make_unique<hsv::DehazedDetector>(std::move(d), hsv::DehazeParams{});
  if (o.min_confidence >= 0) d->set_min_confidence(o.min_confidence);
  return d;
}

}  // namespace horizon
