// Python bindings: the per-frame pipeline and the tracker, over numpy images. Thin by design:
// options are parsed from Python keywords into the library's typed options here, and every
// horizon::Error becomes a ValueError with the library's message.
#include "horizon/error.hpp"
#include "horizon/pipeline.hpp"
#include "horizon/tracker.hpp"
#include "horizon/version.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

namespace py = pybind11;

namespace {

// An H × W × 3 uint8 BGR array as a cv::Mat header over the same memory (no copy).
cv::Mat bgr_view(const py::array_t<uint8_t, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 3 || a.shape(2) != 3)
    throw horizon::Error("image: expected an H × W × 3 uint8 BGR array, got " + std::to_string(a.ndim()) +
                         " dimensions");
  return cv::Mat(int(a.shape(0)), int(a.shape(1)), CV_8UC3, const_cast<uint8_t*>(a.data()));
}

horizon::Method parse_method(const std::string& s) {
  if (s == "ghld") return horizon::Method::kGhld;
  if (s == "hsv") return horizon::Method::kHsv;
  throw horizon::Error("method '" + s + "': expected ghld or hsv");
}

horizon::Preset parse_preset(const std::string& s) {
  if (s == "default") return horizon::Preset::kDefault;
  if (s == "paper") return horizon::Preset::kPaper;
  throw horizon::Error("preset '" + s + "': expected default or paper");
}

horizon::PipelineOptions pipeline_options(const std::string& method, const std::string& preset, double hfov_deg,
                                          const std::string& camera_file, bool dehaze,
                                          std::optional<double> min_confidence) {
  horizon::PipelineOptions o;
  o.detector.method = parse_method(method);
  o.detector.preset = parse_preset(preset);
  o.detector.dehaze = dehaze;
  if (min_confidence) o.detector.min_confidence = *min_confidence;  // checked by the library
  o.hfov_deg = hfov_deg;
  if (!camera_file.empty()) o.camera = horizon::CameraModel::from_yaml(camera_file);
  return o;
}

py::dict result_dict(const horizon::FrameResult& r) {
  py::dict d;
  d["has_horizon"] = r.detection.has_horizon && r.has_attitude;
  d["roll_deg"] = r.has_attitude ? py::cast(r.attitude.roll_deg) : py::none();
  d["pitch_deg"] = r.has_attitude ? py::cast(r.attitude.pitch_deg) : py::none();
  d["confidence"] = r.detection.confidence;
  d["line"] = py::make_tuple(r.detection.line.a, r.detection.line.b, r.detection.line.c);
  d["reason"] = r.detection.reason;
  d["reason_code"] = horizon::reason_name(r.detection.reason_code);
  // The line under min_confidence, with its attitude; None when there is none.
  if (r.detection.candidate) {
    py::dict c;
    c["line"] = d["line"];
    c["roll_deg"] = r.attitude.roll_deg;
    c["pitch_deg"] = r.attitude.pitch_deg;
    c["confidence"] = r.detection.confidence;
    d["candidate"] = c;
  } else {
    d["candidate"] = py::none();
  }
  d["ms"] = r.ms;
  return d;
}

}  // namespace

PYBIND11_MODULE(horizon, m) {
  m.doc() = "Roll and pitch from the horizon line of a forward-looking camera.";
  m.attr("__version__") = HORIZON_VERSION;
  py::register_exception<horizon::Error>(m, "Error", PyExc_ValueError);

  py::class_<horizon::Pipeline>(m, "Pipeline", "One frame from pixels to roll and pitch. One instance per thread.")
      .def(py::init([](const std::string& method, const std::string& preset, double hfov_deg, const std::string& camera,
                       bool dehaze, std::optional<double> min_confidence) {
             return horizon::Pipeline(pipeline_options(method, preset, hfov_deg, camera, dehaze, min_confidence));
           }),
           py::arg("method") = "ghld", py::arg("preset") = "default", py::arg("hfov_deg") = 73.3,
           py::arg("camera") = "", py::arg("dehaze") = false, py::arg("min_confidence") = py::none())
      .def(
          "process",
          [](horizon::Pipeline& p, const py::array_t<uint8_t, py::array::c_style | py::array::forcecast>& image) {
            const cv::Mat bgr = bgr_view(image);
            horizon::FrameResult r;
            {
              py::gil_scoped_release release;
              r = p.process(bgr);
            }
            return result_dict(r);
          },
          py::arg("bgr"), "Detect the horizon in an H × W × 3 uint8 BGR image; returns a dict.");

  py::class_<horizon::Tracker>(m, "Tracker", "Attitude over time: gate and second-order Kalman filter.")
      .def(py::init([]() { return std::make_unique<horizon::Tracker>(horizon::TrackerParams{}); }))
      .def(
          "update",
          [](horizon::Tracker& t, double t_s, std::optional<std::pair<double, double>> roll_pitch_deg) {
            std::optional<horizon::Attitude> z;
            if (roll_pitch_deg) z = horizon::Attitude{roll_pitch_deg->first, roll_pitch_deg->second};
            const horizon::TrackerOutput o = t.update(t_s, z);
            py::dict d;
            d["has_attitude"] = o.has_attitude;
            d["roll_deg"] = o.has_attitude ? py::cast(o.attitude.roll_deg) : py::none();
            d["pitch_deg"] = o.has_attitude ? py::cast(o.attitude.pitch_deg) : py::none();
            d["gated"] = o.gated;
            return d;
          },
          py::arg("t_s"), py::arg("roll_pitch_deg"), "One frame: (roll, pitch) in degrees, or None without a horizon.");
}
