// Python bindings: the per-frame pipeline and the tracker, over numpy images. Thin by design:
// options are parsed from Python keywords into the library's typed options here, and every
// horizon::Error becomes a ValueError with the library's message.
#include "horizon/error.hpp"
#include "horizon/image.hpp"
#include "horizon/pipeline.hpp"
#include "horizon/polar.hpp"
#include "horizon/tracker.hpp"
#include "horizon/version.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

namespace py = pybind11;

namespace {

// An image array as 8-bit BGR: H × W × 3 uint8 as a cv::Mat header over the same memory (no copy
// for a C-contiguous array; others are converted by numpy first); H × W uint8 grey or uint16 (a
// radiometric thermal core's counts) converted into `converted` (to_bgr8). `format_band`
// receives what the array's format tells (band_of_image).
cv::Mat bgr_view(const py::array& any, cv::Mat& converted, horizon::SpectralBand& format_band) {
  format_band = horizon::SpectralBand::kUnknown;
  if (py::isinstance<py::array_t<uint16_t>>(any) && any.ndim() == 2) {
    const auto a = py::array_t<uint16_t, py::array::c_style | py::array::forcecast>::ensure(any);
    const cv::Mat counts(int(a.shape(0)), int(a.shape(1)), CV_16UC1, const_cast<uint16_t*>(a.data()));
    format_band = horizon::band_of_image(counts);
    converted = horizon::to_bgr8(counts, "image");
    return converted;
  }
  if (!py::isinstance<py::array_t<uint8_t>>(any))
    throw horizon::Error(
        "image: expected a uint8 array (H × W × 3 BGR or H × W grey) or an H × W uint16 array, got dtype " +
        std::string(py::str(any.dtype())));
  const auto a = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(any);
  if (a.ndim() == 2) {
    cv::Mat grey(int(a.shape(0)), int(a.shape(1)), CV_8UC1, const_cast<uint8_t*>(a.data()));
    converted = horizon::to_bgr8(grey, "image");
    return converted;
  }
  if (a.ndim() != 3 || a.shape(2) != 3)
    throw horizon::Error("image: expected an H × W × 3 uint8 BGR or H × W grey array, got shape with " +
                         std::to_string(a.ndim()) + " dimensions");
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

// "auto", "bright" or "dark" (horizon::sky_polarity_name).
horizon::SkyPolarity parse_sky_polarity(const std::string& s) {
  for (horizon::SkyPolarity p :
       {horizon::SkyPolarity::kAuto, horizon::SkyPolarity::kBright, horizon::SkyPolarity::kDark})
    if (s == horizon::sky_polarity_name(p)) return p;
  throw horizon::Error("sky_polarity '" + s + "': expected auto, bright or dark");
}

// "unknown", "visible" or "thermal" (horizon::spectral_band_name).
horizon::SpectralBand parse_spectral_band(const std::string& s) {
  for (horizon::SpectralBand b :
       {horizon::SpectralBand::kUnknown, horizon::SpectralBand::kVisible, horizon::SpectralBand::kThermal})
    if (s == horizon::spectral_band_name(b)) return b;
  throw horizon::Error("spectral_band '" + s + "': expected unknown, visible or thermal");
}

horizon::PipelineOptions pipeline_options(const std::string& method, const std::string& preset, double hfov_deg,
                                          const std::string& camera_file, bool dehaze,
                                          std::optional<double> min_confidence,
                                          const std::optional<std::string>& sky_polarity,
                                          std::optional<double> altitude_m, bool rectify,
                                          const std::optional<std::string>& spectral_band) {
  horizon::PipelineOptions o;
  o.detector.method = parse_method(method);
  o.detector.preset = parse_preset(preset);
  o.detector.dehaze = dehaze;
  if (min_confidence) o.detector.min_confidence = *min_confidence;  // checked by the library
  if (sky_polarity) o.detector.sky_polarity = parse_sky_polarity(*sky_polarity);
  if (spectral_band) o.detector.band = parse_spectral_band(*spectral_band);
  o.hfov_deg = hfov_deg;
  if (!camera_file.empty()) o.camera = horizon::CameraModel::from_yaml(camera_file);
  o.altitude_m = altitude_m;  // checked by the library
  o.rectify = rectify;
  return o;
}

// What Pipeline.process returns: attributes, and r["name"] for the same.
struct PyResult {
  bool has_horizon = false;
  std::optional<double> roll_deg, pitch_deg;              // None without an attitude
  std::optional<double> roll_sigma_deg, pitch_sigma_deg;  // the detector's 1σ; None where it has none
  double confidence = 0;
  std::array<double, 3> line{0, 0, 0};  // a, b, c of a·x + b·y + c = 0, sky positive
  std::string reason, reason_code;
  py::object candidate = py::none();                  // the line under min_confidence, or None
  py::object p1 = py::none(), p2 = py::none();        // (x, y) where the line meets the border, or None
  std::vector<std::pair<double, double>> horizon_px;  // the curve under lens distortion, else empty
  double dip_deg = 0;
  double ms = 0;
};

PyResult to_result(const horizon::FrameResult& r) {
  PyResult o;
  o.has_horizon = r.detection.has_horizon && r.has_attitude;
  if (r.has_attitude) {
    o.roll_deg = r.attitude.roll_deg;
    o.pitch_deg = r.attitude.pitch_deg;
    if (r.has_sigma) {
      o.roll_sigma_deg = r.roll_sigma_deg;
      o.pitch_sigma_deg = r.pitch_sigma_deg;
    }
  }
  o.confidence = r.detection.confidence;
  o.line = {r.detection.line.a, r.detection.line.b, r.detection.line.c};
  o.reason = r.detection.reason;
  o.reason_code = horizon::reason_name(r.detection.reason_code);
  if (r.detection.candidate) {
    py::dict c;
    c["line"] = py::make_tuple(o.line[0], o.line[1], o.line[2]);
    c["roll_deg"] = r.attitude.roll_deg;
    c["pitch_deg"] = r.attitude.pitch_deg;
    c["confidence"] = r.detection.confidence;
    o.candidate = c;
  }
  if (r.detection.has_horizon || r.detection.candidate) {
    o.p1 = py::make_tuple(r.p1.x, r.p1.y);
    o.p2 = py::make_tuple(r.p2.x, r.p2.y);
  }
  for (const cv::Point2d& q : r.horizon_px) o.horizon_px.emplace_back(q.x, q.y);
  o.dip_deg = r.dip_deg;
  o.ms = r.ms;
  return o;
}

// The polarized-light heading of a sky mosaic (IMX250MZR layout), as `horizon heading` gives it.
py::dict heading(const py::array& mosaic, const std::string& time_utc, double lat_deg, double lon_deg, double roll_deg,
                 double pitch_deg, const std::string& camera, double hfov_deg) {
  if (!py::isinstance<py::array_t<uint8_t>>(mosaic) || mosaic.ndim() != 2)
    throw horizon::Error("mosaic: expected an H × W uint8 polarization mosaic");
  const auto a = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(mosaic);
  const cv::Mat m(int(a.shape(0)), int(a.shape(1)), CV_8UC1, const_cast<uint8_t*>(a.data()));
  horizon::Observer obs;
  obs.lat_deg = lat_deg;
  obs.lon_deg = lon_deg;
  obs.validate();
  const horizon::UtcTime utc = horizon::parse_utc(time_utc);
  horizon::HeadingResult h;
  {
    py::gil_scoped_release release;
    const horizon::StokesImage st = horizon::stokes_from_mosaic(m);
    // As `horizon heading` does: a camera file without a calibrated rotation points up.
    horizon::CameraModel cam =
        camera.empty() ? horizon::sky_camera_from_hfov(st.I.size(), hfov_deg) : horizon::CameraModel::from_yaml(camera);
    if (!camera.empty() && !cam.has_calibrated_rotation) cam.R_body_cam = horizon::sky_R_body_cam();
    h = horizon::estimate_heading(st, cam, horizon::sun_position_erfa(utc, obs), {roll_deg, pitch_deg});
  }
  py::dict d;
  d["has_heading"] = h.has_heading;
  d["heading_deg"] = h.has_heading ? py::cast(h.heading_deg) : py::none();
  d["heading_uncompensated_deg"] = h.has_heading ? py::cast(h.heading_uncompensated_deg) : py::none();
  d["heading_sigma_deg"] = h.pixels > 0 ? py::cast(h.heading_sigma_deg) : py::none();  // also when over max_sigma
  d["residual_deg"] = h.residual_deg;
  d["dop"] = h.dop;
  d["pixels"] = h.pixels;
  d["sun_azimuth_deg"] = h.sun.azimuth_deg;
  d["sun_elevation_deg"] = h.sun.elevation_deg;
  d["reason"] = h.reason;
  d["reason_code"] = h.has_heading ? "" : horizon::reason_name(h.reason_code);
  return d;
}

}  // namespace

PYBIND11_MODULE(horizon, m) {
  m.doc() = "Roll and pitch from the horizon line of a forward-looking camera.";
  m.attr("__version__") = HORIZON_VERSION;
  py::register_exception<horizon::Error>(m, "Error", PyExc_ValueError);

  py::class_<PyResult>(m, "Result", "One frame's horizon and attitude (Pipeline.process).")
      .def_readonly("has_horizon", &PyResult::has_horizon)
      .def_readonly("roll_deg", &PyResult::roll_deg)
      .def_readonly("pitch_deg", &PyResult::pitch_deg)
      .def_readonly("roll_sigma_deg", &PyResult::roll_sigma_deg)
      .def_readonly("pitch_sigma_deg", &PyResult::pitch_sigma_deg)
      .def_readonly("confidence", &PyResult::confidence)
      .def_property_readonly("line", [](const PyResult& r) { return py::make_tuple(r.line[0], r.line[1], r.line[2]); })
      .def_readonly("reason", &PyResult::reason)
      .def_readonly("reason_code", &PyResult::reason_code)
      .def_readonly("candidate", &PyResult::candidate)
      .def_readonly("p1", &PyResult::p1)
      .def_readonly("p2", &PyResult::p2)
      .def_readonly("horizon_px", &PyResult::horizon_px)
      .def_readonly("dip_deg", &PyResult::dip_deg)
      .def_readonly("ms", &PyResult::ms)
      .def("__getitem__", [](py::object self, const std::string& key) { return self.attr(key.c_str()); })
      .def("__repr__", [](const PyResult& r) {
        return r.has_horizon ? "<horizon.Result roll " + std::to_string(*r.roll_deg) + " pitch " +
                                   std::to_string(*r.pitch_deg) + " confidence " + std::to_string(r.confidence) + ">"
                             : "<horizon.Result no horizon: " + r.reason + ">";
      });

  py::class_<horizon::Pipeline>(m, "Pipeline", "One frame from pixels to roll and pitch. One instance per thread.")
      .def(py::init([](const std::string& method, const std::string& preset, double hfov_deg, const std::string& camera,
                       bool dehaze, std::optional<double> min_confidence, std::optional<std::string> sky_polarity,
                       std::optional<double> altitude_m, bool rectify, std::optional<std::string> spectral_band) {
             return horizon::Pipeline(pipeline_options(method, preset, hfov_deg, camera, dehaze, min_confidence,
                                                       sky_polarity, altitude_m, rectify, spectral_band));
           }),
           py::arg("method") = "ghld", py::arg("preset") = "default", py::arg("hfov_deg") = 73.3,
           py::arg("camera") = "", py::arg("dehaze") = false, py::arg("min_confidence") = py::none(),
           py::arg("sky_polarity") = py::none(), py::arg("altitude_m") = py::none(), py::arg("rectify") = true,
           py::arg("spectral_band") = py::none(),
           "sky_polarity: 'auto', 'bright' or 'dark' (a thermal camera: its cold sky is the dark side); "
           "None for the preset's own. spectral_band: 'thermal', 'visible' or 'unknown', what the camera sees, "
           "which tells the sky's side under 'auto' (None: the camera file's). altitude_m: the camera's height over "
           "the horizon's surface, m, for the dip correction (None: none). rectify: with a distorting lens, detect on "
           "the frame remapped to a "
           "pinhole (False: on the raw frame).")
      .def(
          "process",
          [](horizon::Pipeline& p, const py::array& image) {
            cv::Mat converted;
            horizon::SpectralBand format_band;
            const cv::Mat bgr = bgr_view(image, converted, format_band);
            horizon::FrameResult r;
            {
              py::gil_scoped_release release;
              r = p.process(bgr, nullptr, format_band);
            }
            return to_result(r);
          },
          py::arg("image"),
          "Detect the horizon in an H × W × 3 uint8 BGR or H × W grey image, or an H × W uint16 image (a "
          "radiometric thermal camera's counts: read as spectral_band 'thermal' where the Pipeline has none). "
          "Returns a Result: "
          "has_horizon, roll_deg, pitch_deg, confidence, line (a, b, c), reason, reason_code, candidate, p1 and "
          "p2 (where the line meets the border), horizon_px (its curve under lens distortion), dip_deg, ms "
          "(attributes, or r['roll_deg']).");

  py::class_<horizon::Tracker>(m, "Tracker",
                               "Attitude over time: gate and second-order Kalman filter (noise learned from the "
                               "measurements), with a gyro fused in an EKF.")
      .def(py::init([]() { return std::make_unique<horizon::Tracker>(horizon::TrackerParams{}); }))
      .def(
          "add_gyro",
          [](horizon::Tracker& t, const std::vector<std::array<double, 4>>& samples) {
            std::vector<horizon::ImuSample> v;
            for (const auto& s : samples) v.push_back({s[0], s[1], s[2], s[3]});
            t.add_imu(v);
          },
          py::arg("samples"), "Gyro samples (t_s, gx_rad_s, gy_rad_s, gz_rad_s), body rates, in time order.")
      .def(
          "update",
          [](horizon::Tracker& t, double t_s, py::object measurement,
             std::optional<std::vector<std::array<double, 4>>> gyro) {
            if (gyro) {
              std::vector<horizon::ImuSample> v;
              for (const auto& s : *gyro) v.push_back({s[0], s[1], s[2], s[3]});
              t.add_imu(v);
            }
            std::optional<horizon::Attitude> z;
            if (py::isinstance<PyResult>(measurement)) {
              const auto& r = measurement.cast<const PyResult&>();
              if (r.has_horizon) z = horizon::Attitude{*r.roll_deg, *r.pitch_deg};
            } else if (!measurement.is_none()) {
              const auto rp = measurement.cast<std::pair<double, double>>();
              z = horizon::Attitude{rp.first, rp.second};
            }
            const horizon::TrackerOutput o = t.update(t_s, z);
            py::dict d;
            d["has_attitude"] = o.has_attitude;
            d["roll_deg"] = o.has_attitude ? py::cast(o.attitude.roll_deg) : py::none();
            d["pitch_deg"] = o.has_attitude ? py::cast(o.attitude.pitch_deg) : py::none();
            d["gated"] = o.gated;
            d["gyro_used"] = o.gyro_used;
            d["roll_sigma_deg"] = o.has_attitude ? py::cast(o.roll_sigma_deg) : py::none();  // the filter's 1σ
            d["pitch_sigma_deg"] = o.has_attitude ? py::cast(o.pitch_sigma_deg) : py::none();
            d["roll_meas_sigma_deg"] = o.roll_meas_sigma_deg;  // the measurement noise learned so far
            d["pitch_meas_sigma_deg"] = o.pitch_meas_sigma_deg;
            return d;
          },
          py::arg("t_s"), py::arg("measurement"), py::arg("gyro") = py::none(),
          "One frame: a Pipeline Result, (roll, pitch) in degrees, or None without a horizon; `gyro`: samples "
          "(t_s, gx, gy, gz) up to this frame, as add_gyro takes them.");

  m.def("heading", &heading, py::arg("mosaic"), py::arg("time_utc"), py::arg("lat_deg"), py::arg("lon_deg"),
        py::arg("roll_deg") = 0.0, py::arg("pitch_deg") = 0.0, py::arg("camera") = "", py::arg("hfov_deg") = 90.0,
        "Heading (deg from true north) from a sky-pointing polarization mosaic (IMX250MZR), the time (ISO UTC), "
        "the place, and the roll and pitch for the tilt compensation; the sun by ERFA.");
}
