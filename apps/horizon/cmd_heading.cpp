// horizon heading : polarized-light heading with tilt compensation (seed 001, Sections 3–4).
#include "commands.hpp"
#include "common.hpp"
#include "heading.hpp"

#include "horizon/csv.hpp"
#include "horizon/frame_source.hpp"
#include "horizon/polar.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace fs = std::filesystem;

namespace horizon::cli {

namespace {

cv::Mat read_grey(const std::string& path) {
  check_image_file(path);
  cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw Error(path + ": cannot decode");
  return m;
}

struct Row {
  std::string i0, i45, i90, i135, mosaic, time;
  double lat = std::nan(""), lon = std::nan(""), roll = 0, pitch = 0;
};

HeadingResult solve(const HeadingArgs& a, const Row& r, double& ms) {
  if (r.time.empty()) throw Error("missing time (--time or a time_utc column)");
  if (!std::isfinite(r.lat) || !std::isfinite(r.lon))
    throw Error("missing place (--lat and --lon, or lat_deg/lon_deg columns)");
  if (!std::isfinite(r.roll) || !std::isfinite(r.pitch)) throw Error("roll and pitch must be finite");
  Observer o;
  o.lat_deg = r.lat;
  o.lon_deg = r.lon;
  o.height_m = a.height;
  o.pressure_hpa = a.pressure;
  o.temperature_c = a.temperature;
  const UtcTime t = parse_utc(r.time);
  const SunPosition sun = a.sun_model == "paper" ? sun_position_paper(t, o) : sun_position_erfa(t, o);
  StokesImage st;
  cv::Mat first;
  if (!r.mosaic.empty()) {
    first = read_grey(r.mosaic);
  } else {
    if (r.i0.empty() || r.i45.empty() || r.i90.empty() || r.i135.empty())
      throw Error("give the four polarizer images (--i0 --i45 --i90 --i135) or --mosaic");
    first = read_grey(r.i0);
  }
  cv::Mat others[3];
  if (r.mosaic.empty()) others[0] = read_grey(r.i45), others[1] = read_grey(r.i90), others[2] = read_grey(r.i135);
  CameraModel cam;
  if (!a.camera_file.empty()) {
    cam = CameraModel::from_yaml(a.camera_file);
    if (!cam.has_calibrated_rotation) cam.R_body_cam = sky_R_body_cam();
  } else {
    cam = sky_camera_from_hfov(r.mosaic.empty() ? first.size() : cv::Size(first.cols / 2, first.rows / 2), a.hfov);
  }
  // ms: Stokes analysis and the fit, decoding and the camera file excluded.
  const auto t0 = std::chrono::steady_clock::now();
  if (!r.mosaic.empty())
    st = stokes_from_mosaic(first);
  else
    st = stokes_from_four(first, others[0], others[1], others[2]);
  const HeadingResult h = estimate_heading(st, cam, sun, Attitude{r.roll, r.pitch}, a.params);
  ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return h;
}

std::string f3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

// The output columns after `row` (batch) and the values of one result.
constexpr const char* kColumns =
    "heading_deg,heading_sigma_deg,heading_uncompensated_deg,sun_azimuth_deg,sun_elevation_deg,"
    "sun_elevation_fitted_deg,dop,residual_deg,pixels,ms,reason,reason_code";
std::string row_text(const HeadingResult& h, double ms) {
  const bool fitted = h.pixels > 0;  // the fit ran (its σ is known, also above --max-sigma)
  std::string why = h.reason;
  std::replace(why.begin(), why.end(), ',', ';');
  return (h.has_heading ? f3(h.heading_deg) : "") + ',' + (fitted ? f3(h.heading_sigma_deg) : "") + ',' +
         (h.has_heading ? f3(h.heading_uncompensated_deg) : "") + ',' + f3(h.sun.azimuth_deg) + ',' +
         f3(h.sun.elevation_deg) + ',' +
         (fitted && h.sun_elevation_fitted_deg != 0 ? f3(h.sun_elevation_fitted_deg) : "") + ',' +
         (fitted ? f3(h.dop) : "") + ',' + (fitted ? f3(h.residual_deg) : "") + ',' + std::to_string(h.pixels) + ',' +
         f3(ms) + ',' + why + ',' + (h.has_heading ? "" : reason_name(h.reason_code));
}

int run_single(const HeadingArgs& a) {
  Row r{a.i0, a.i45, a.i90, a.i135, a.mosaic, a.time, a.lat, a.lon, a.roll, a.pitch};
  double ms = 0;
  const HeadingResult h = solve(a, r, ms);
  std::printf("%s\n", kColumns);
  std::printf("%s\n", row_text(h, ms).c_str());
  if (!h.has_heading) std::fprintf(stderr, "horizon heading: no heading: %s\n", h.reason.c_str());
  return h.has_heading ? 0 : 1;
}

// The batch file's columns; image paths are relative to the file.
struct BatchColumns {
  int i0, i45, i90, i135, mosaic, time, lat, lon, roll, pitch;
};

BatchColumns batch_columns(const CsvTable& t) {
  const BatchColumns c{t.column("i0"),       t.column("i45"),      t.column("i90"),     t.column("i135"),
                       t.column("mosaic"),   t.column("time_utc"), t.column("lat_deg"), t.column("lon_deg"),
                       t.column("roll_deg"), t.column("pitch_deg")};
  if ((c.mosaic < 0 && (c.i0 < 0 || c.i45 < 0 || c.i90 < 0 || c.i135 < 0)) || c.time < 0 || c.lat < 0 || c.lon < 0)
    throw Error(t.path + ": expected columns i0,i45,i90,i135 (or mosaic),time_utc,lat_deg,lon_deg,roll_deg,pitch_deg");
  // Without them the tilt compensation would be off for every row, silently.
  if (c.roll < 0 || c.pitch < 0)
    throw Error(t.path + ": no roll_deg/pitch_deg columns; the tilt compensation needs them (0 for a level camera)");
  return c;
}

// One batch row; a number that does not parse is an error naming the line and the column.
Row batch_row(const CsvTable& t, size_t i, const BatchColumns& c, const fs::path& base) {
  auto path = [&](int col) {
    const std::string& v = t.cell(i, col);
    return v.empty() ? v : (base / v).string();
  };
  auto number = [&](int col, double fallback) { return t.number(i, col, fallback); };
  auto tilt = [&](int col) {
    const double v = t.number(i, col, std::nan(""));
    if (!std::isfinite(v))
      throw Error(t.path + ": line " + std::to_string(t.line[i]) + ": " + t.header[size_t(col)] +
                  " is empty; the tilt compensation needs the row's roll and pitch");
    return v;
  };
  return Row{path(c.i0),
             path(c.i45),
             path(c.i90),
             path(c.i135),
             path(c.mosaic),
             t.cell(i, c.time),
             number(c.lat, std::nan("")),
             number(c.lon, std::nan("")),
             tilt(c.roll),
             tilt(c.pitch)};
}

// One batch row's result, for the truth tables: NaN without a heading.
struct Got {
  double heading_deg, uncompensated_deg, sigma_deg;
};

// Errors in one bin of a truth table.
struct ErrorBin {
  int rows = 0, answered = 0, within1 = 0, within2 = 0;
  double se = 0, max_abs = 0;
  void add(const Got& g, double error_deg) {
    ++rows;
    if (!std::isfinite(g.heading_deg)) return;
    ++answered;
    se += error_deg * error_deg;
    max_abs = std::max(max_abs, std::fabs(error_deg));
    within1 += std::fabs(error_deg) <= g.sigma_deg;
    within2 += std::fabs(error_deg) <= 2 * g.sigma_deg;
  }
};

void print_bins(FILE* f, const char* title, const std::vector<std::pair<std::string, ErrorBin>>& bins) {
  std::fprintf(f,
               "| %s | rows | answered | RMSE (°) | max (°) | within 1σ | within 2σ |\n|---|---|---|---|---|---|---|\n",
               title);
  for (const auto& [name, b] : bins) {
    if (b.rows == 0) continue;
    const int n = std::max(1, b.answered);
    std::fprintf(f, "| %s | %d | %d | %.3f | %.3f | %.0f %% | %.0f %% |\n", name.c_str(), b.rows, b.answered,
                 std::sqrt(b.se / n), b.max_abs, 100.0 * b.within1 / n, 100.0 * b.within2 / n);
  }
}

// Against simulate --sky's truth.csv: the RMSE compensated and not, and the error by sun elevation
// (10° bins) and by tilt (the larger of |roll|, |pitch|, 10° bins), with how often the 1σ holds.
void print_truth_tables(const std::string& truth_path, const std::vector<Got>& got, FILE* f) {
  const CsvTable truth = read_csv(truth_path, "truth file");
  const int ch = truth.column("heading_deg"), ce = truth.column("sun_elevation_deg"), cr = truth.column("roll_deg"),
            cp = truth.column("pitch_deg");
  if (ch < 0 || ce < 0 || cr < 0 || cp < 0)
    throw Error(truth_path +
                ": expected simulate --sky's truth.csv (heading_deg, roll_deg, pitch_deg, sun_elevation_deg)");
  double su = 0;
  ErrorBin all;
  std::vector<std::pair<std::string, ErrorBin>> by_sun(9), by_tilt(4);
  for (int k = 0; k < 9; ++k)
    by_sun[size_t(k)].first = std::to_string(10 * k) + "–" + std::to_string(10 * k + 10) + "°";
  for (int k = 0; k < 4; ++k)
    by_tilt[size_t(k)].first = std::to_string(10 * k) + "–" + std::to_string(10 * k + 10) + "°";
  for (size_t i = 0; i < got.size() && i < truth.rows.size(); ++i) {
    const double h = truth.number(i, ch, std::nan("")), el = truth.number(i, ce, std::nan(""));
    const double tilt = std::max(std::fabs(truth.number(i, cr, 0)), std::fabs(truth.number(i, cp, 0)));
    if (!std::isfinite(h) || !std::isfinite(el)) continue;
    const double e = std::remainder(got[i].heading_deg - h, 360.0);
    if (std::isfinite(e)) su += std::pow(std::remainder(got[i].uncompensated_deg - h, 360.0), 2);
    all.add(got[i], e);
    by_sun[size_t(std::clamp(int(el / 10), 0, 8))].second.add(got[i], e);
    by_tilt[size_t(std::clamp(int(tilt / 10), 0, 3))].second.add(got[i], e);
  }
  const int n = std::max(1, all.answered);
  std::fprintf(f, "heading RMSE over %d rows: compensated %.4f°, uncompensated %.4f° (%.1f %% lower)\n", all.answered,
               std::sqrt(all.se / n), std::sqrt(su / n),
               100.0 * (1 - std::sqrt(all.se / n) / std::max(1e-12, std::sqrt(su / n))));
  print_bins(f, "sun elevation", by_sun);
  print_bins(f, "tilt", by_tilt);
  print_bins(f, "all", {{"all", all}});
}

int run_batch(const HeadingArgs& a) {
  const CsvTable batch = read_csv(a.batch, "batch file");
  const fs::path base = fs::path(a.batch).parent_path();
  const BatchColumns cols = batch_columns(batch);
  std::ofstream file;
  std::ostream* out = &std::cout;
  if (a.out != "-") {
    file.open(a.out);
    if (!file) throw Error(a.out + ": cannot write");
    out = &file;
  }
  *out << "row," << kColumns << '\n';
  int failed = 0;
  std::vector<Got> got;
  for (size_t i = 0; i < batch.rows.size(); ++i) {
    const int row = int(i);
    double ms = 0;
    try {
      const HeadingResult h = solve(a, batch_row(batch, i, cols, base), ms);
      *out << row << ',' << row_text(h, ms) << '\n';
      if (!h.has_heading) {
        ++failed;
        std::fprintf(stderr, "horizon heading: row %d: %s\n", row, h.reason.c_str());
      }
      got.push_back({h.has_heading ? h.heading_deg : std::nan(""),
                     h.has_heading ? h.heading_uncompensated_deg : std::nan(""), h.heading_sigma_deg});
    } catch (const Error& e) {
      ++failed;
      std::fprintf(stderr, "horizon heading: row %d: %s\n", row, e.what());
      std::string why = e.what();
      std::replace(why.begin(), why.end(), ',', ';');
      *out << row << ",,,,,,,,,,," << why << ",error\n";
      got.push_back({std::nan(""), std::nan(""), 0});
    }
  }
  if (!a.truth.empty()) print_truth_tables(a.truth, got, a.out == "-" ? stderr : stdout);
  if (failed) std::fprintf(stderr, "horizon heading: %d of %zu rows without a heading\n", failed, batch.rows.size());
  return failed ? 1 : 0;
}

}  // namespace

int run_heading(const HeadingArgs& a) {
  a.params.validate();  // before any row
  return a.batch.empty() ? run_single(a) : run_batch(a);
}

Runner add_heading(CLI::App& app) {
  auto a = std::make_shared<HeadingArgs>();
  CLI::App* c = app.add_subcommand("heading", "Polarized-light heading with tilt compensation");
  c->add_option("--i0", a->i0, "Image behind the 0° polarizer");
  c->add_option("--i45", a->i45, "Image behind the 45° polarizer");
  c->add_option("--i90", a->i90, "Image behind the 90° polarizer");
  c->add_option("--i135", a->i135, "Image behind the 135° polarizer");
  c->add_option("--mosaic", a->mosaic, "Division-of-focal-plane mosaic (IMX250MZR layout)");
  c->add_option("--time", a->time, "UTC time, ISO 8601 (2026-06-21T10:00:00Z)");
  c->add_option("--lat", a->lat, "Latitude, degrees north");
  c->add_option("--lon", a->lon, "Longitude, degrees east");
  c->add_option("--roll", a->roll, "Roll from the horizon, degrees")->capture_default_str();
  c->add_option("--pitch", a->pitch, "Pitch from the horizon, degrees")->capture_default_str();
  c->add_option("--camera", a->camera_file, "Sky camera: ROS camera_info or Kalibr camchain YAML");
  c->add_option("--hfov", a->hfov, "Sky camera horizontal field of view without --camera, degrees")
      ->capture_default_str();
  c->add_option("--height", a->height, "Height above the ellipsoid, m")->capture_default_str();
  c->add_option("--pressure", a->pressure, "Air pressure for refraction, hPa")->capture_default_str();
  c->add_option("--temperature", a->temperature, "Air temperature for refraction, °C")->capture_default_str();
  c->add_option("--sun", a->sun_model, "Sun model: erfa (default) or paper")
      ->check(CLI::IsMember({"erfa", "paper"}))
      ->capture_default_str();
  c->add_option("--batch", a->batch, "CSV: i0,i45,i90,i135 (or mosaic),time_utc,lat_deg,lon_deg,roll_deg,pitch_deg");
  c->add_option("--out,-o", a->out, "Batch output CSV (- = stdout)")->capture_default_str();
  c->add_option("--truth", a->truth,
                "With --batch: truth.csv of horizon simulate --sky; prints the RMSE and the error by sun elevation and "
                "tilt (on stdout with --out FILE, else on stderr)");
  c->add_option("--max-sigma", a->params.max_sigma_deg, "Give no heading when its 1σ exceeds this, degrees")
      ->capture_default_str();
  c->add_option("--pixel-step", a->params.pixel_step,
                "sun-vector: use every N-th row and column of the Stokes image (2: a quarter of the cost)")
      ->capture_default_str();
  add_enum_option(c, "--method", a->params.method, {HeadingMethod::kSunVector, HeadingMethod::kScan},
                  heading_method_name, "sun-vector: every pixel at once; scan: seed 001's fit of the heading");
  return [a] { return run_heading(*a); };
}

}  // namespace horizon::cli

namespace horizon::cli {

namespace {
struct SunArgs {
  std::string time;
  double lat = std::nan(""), lon = std::nan(""), height = 0, pressure = 1013.25, temperature = 15,
         delta_t = std::nan("");
};
}  // namespace

Runner add_sun(CLI::App& app) {
  auto a = std::make_shared<SunArgs>();
  CLI::App* c = app.add_subcommand("sun", "The sun's azimuth and elevation by ERFA and by the second paper's formulas");
  c->add_option("--time", a->time, "UTC time, ISO 8601 (an offset like -07:00 is applied)")->required();
  c->add_option("--lat", a->lat, "Latitude, degrees north")->required();
  c->add_option("--lon", a->lon, "Longitude, degrees east")->required();
  c->add_option("--height", a->height, "Height, m")->capture_default_str();
  c->add_option("--pressure", a->pressure, "Pressure, hPa (0 = no refraction)")->capture_default_str();
  c->add_option("--temperature", a->temperature, "Temperature, °C")->capture_default_str();
  c->add_option("--delta-t", a->delta_t, "TT − UT1 in seconds (NREL SPA's ΔT); default: from the leap seconds");
  return [a] {
    Observer o;
    o.lat_deg = a->lat;
    o.lon_deg = a->lon;
    o.height_m = a->height;
    o.pressure_hpa = a->pressure;
    o.temperature_c = a->temperature;
    o.delta_t_s = a->delta_t;
    const UtcTime t = parse_utc(a->time);
    const SunPosition e = sun_position_erfa(t, o), p = sun_position_paper(t, o);
    std::printf("model,azimuth_deg,elevation_deg,zenith_deg\n");
    std::printf("erfa,%.5f,%.5f,%.5f\n", e.azimuth_deg, e.elevation_deg, 90 - e.elevation_deg);
    std::printf("paper,%.5f,%.5f,%.5f\n", p.azimuth_deg, p.elevation_deg, 90 - p.elevation_deg);
    return 0;
  };
}

}  // namespace horizon::cli
