// Polarized-light heading with tilt compensation (seed 001, Sections 3–4), and the sun's position.
//
// Frames: world NED, body FRD, R_wb = Rz(heading)·Ry(pitch)·Rx(roll). The sky camera looks along
// body up (−z); the image's top edge points to body forward, so image +x is body left:
// R_body_cam = [cam x → −y_b, cam y → −x_b, cam z → −z_b]. Polarizer and AoP angles are measured in
// the image from +x toward +y (clockwise as displayed); the AoP of a pixel is the angle of the
// E-vector's projection on the sensor plane, atan2(e_y, e_x); a polarizer at angle a passes
// I/2·(1 + DoP·cos 2(AoP − a)). Heading: true north, clockwise, [0, 360).
#pragma once

#include "horizon/camera.hpp"
#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <limits>
#include <string>

namespace horizon {

struct UtcTime {
  int year = 2000, month = 1, day = 1, hour = 0, minute = 0;
  double second = 0;
};
// "2026-06-21T10:00:00Z" (a trailing Z or +00:00; other offsets are applied). Throws horizon::Error.
UtcTime parse_utc(const std::string& iso);

struct Observer {
  double lat_deg = 0, lon_deg = 0;  // geodetic, east positive
  double height_m = 0;
  double pressure_hpa = 1013.25;  // 0 = no refraction
  double temperature_c = 15;
  // TT − UT1 in seconds, as NREL SPA takes it (UT1 = UTC): the ephemeris is read at UTC + ΔT.
  // NaN = TT from the leap-second table. UT1 is taken as UTC (|UT1 − UTC| < 0.9 s).
  double delta_t_s = std::numeric_limits<double>::quiet_NaN();
  void validate() const;
};

struct SunPosition {
  double azimuth_deg = 0;    // from true north, clockwise (eastward), [0, 360)
  double elevation_deg = 0;  // above the horizon, refraction included where the model has it
};

// IAU SOFA/ERFA (Debian's liberfa): the Sun's barycentric place from eraEpv00, then eraAtco13
// (light time, aberration, precession–nutation, Earth rotation, diurnal parallax, refraction).
SunPosition sun_position_erfa(const UtcTime& utc, const Observer& obs);
// Seed 001, Section 3: declination from the day angle θ = 2π(D − D0)/365.2422 with the 1985
// vernal-equinox term D0 = 79.6764 + 0.2422(Y − 1985) − INT((Y − 1985)/4); equation of time E_t;
// true solar time S_t = UTC + lon/15 + E_t/60; hour angle ω = 15°(S_t − 12); altitude and
// azimuth from the spherical triangle. No refraction.
SunPosition sun_position_paper(const UtcTime& utc, const Observer& obs);

// The sky camera: optical axis along body up, image top toward body forward.
cv::Matx33d sky_R_body_cam();
CameraModel sky_camera_from_hfov(cv::Size size, double hfov_deg);

struct StokesParams {
  int min_level = 6;    // any polarizer image at or below: under-exposed, masked (8-bit levels)
  int max_level = 250;  // any at or above: saturated, masked
  void validate() const;
};
struct StokesImage {
  cv::Mat I, Q, U;         // CV_32F
  cv::Mat aop_rad;         // ½·atan2(U, Q), in (−π/2, π/2], to about 1e-4 rad (cv::phase)
  cv::Mat dop;             // √(Q² + U²)/I
  cv::Mat valid;           // CV_8U, 255 where usable
  double pixel_pitch = 1;  // input pixels per Stokes pixel (2 for a mosaic)
  // σ of Q and of U (grey levels), from the redundancy I0 + I90 = I45 + I135 over the valid
  // pixels: the sensor's noise and quantisation, and whatever else breaks the ideal polarizers.
  double qu_noise = 0;
};
// Four 8-bit grey images behind polarizers at 0°, 45°, 90°, 135°. Throws on unequal sizes/types.
StokesImage stokes_from_four(const cv::Mat& i0, const cv::Mat& i45, const cv::Mat& i90, const cv::Mat& i135,
                             const StokesParams& params = {});
// A division-of-focal-plane mosaic (IMX250MZR: row 0 = 90°, 45°; row 1 = 135°, 0°), one Stokes
// pixel per 2×2 super-pixel.
StokesImage stokes_from_mosaic(const cv::Mat& mosaic, const StokesParams& params = {});

// How the heading is solved for.
enum class HeadingMethod : uint8_t {
  // Every polarized pixel at once: the sun vector as the eigenvector of the E-vectors' scatter,
  // weighted by the Stokes noise and robustly, then the heading on the ephemeris' elevation cone
  // (src/polar/sun_vector.hpp).
  kSunVector,
  // Seed 001, Section 4: a scan of ψ and a golden-section search of the AoP misfit on an even
  // grid of max_pixels pixels.
  kScan,
};
const char* heading_method_name(HeadingMethod method);  // "sun-vector", "scan"

struct HeadingParams {
  HeadingMethod method = HeadingMethod::kSunVector;
  int max_pixels = 1500;         // kScan: pixels used in the fit (an even grid of the valid ones)
  double min_dop = 0.03;         // less polarized pixels carry no direction
  double coarse_step_deg = 2.0;  // kScan: the scan's step
  // kSunVector: every pixel_step-th row and column of the Stokes image (1: every pixel; 2 costs a
  // quarter and doubles the noise of the heading).
  int pixel_step = 1;
  // A heading whose 1σ (HeadingResult::heading_sigma_deg) exceeds this is not given: the sun near
  // the zenith, or a sky too cloudy or too small to fix it.
  double max_sigma_deg = 5.0;
  void validate() const;
};
struct HeadingResult {
  bool has_heading = false;
  Reason reason_code = Reason::kNone;  // why there is no heading
  std::string reason;
  double heading_deg = 0;                // compensated with roll and pitch
  double heading_uncompensated_deg = 0;  // the image centre taken as the zenith
  // 1σ of heading_deg: the spread of the solution over a delete-one-block jackknife of the sky
  // (4 × 4 blocks). Set whenever the fit ran, also when it exceeds max_sigma_deg.
  double heading_sigma_deg = 0;
  // The elevation of the sun vector fitted without the ephemeris' elevation: a check on the time,
  // the place and the single-scattering model (kSunVector only; 0 otherwise).
  double sun_elevation_fitted_deg = 0;
  double residual_deg = 0;  // RMS AoP residual of the compensated fit
  double dop = 0;           // mean DoP of the pixels used
  int pixels = 0;
  SunPosition sun;
};
// Fit the heading to the measured AoP field (single-scattering Rayleigh sky: the E-vector is
// perpendicular to the plane through the sun and the viewing direction). Every pixel's ray is
// rotated by the roll and pitch into the level frame (seed 001 eq. 22 and its transfer matrix),
// so tilt does not bias the heading. The 180° ambiguity of the AoP is resolved with the known
// sun: its elevation, and of two fits ψ and ψ + 180° the one whose predicted DoP pattern fits
// better. No heading (has_heading false, with a reason) at night, with too few polarized pixels,
// or when the 1σ exceeds params.max_sigma_deg.
HeadingResult estimate_heading(const StokesImage& stokes, const CameraModel& sky_camera, const SunPosition& sun,
                               const Attitude& attitude, const HeadingParams& params = {});

}  // namespace horizon
