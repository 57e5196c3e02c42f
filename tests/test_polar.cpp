// Polarized-light heading (seed 001, Sections 3–4): Stokes, the sun, the heading, bad input.
#include "horizon/polar.hpp"
#include "horizon/sim.hpp"
#include "test_util.hpp"

#include <random>

using namespace horizon;

namespace {
const CameraModel kSky = sky_camera_from_hfov({160, 128}, 90);
}

TEST(Sun, NrelSpaWorkedExample) {
  // Reda & Andreas 2004: 2003-10-17 12:30:30 local (UTC−7), 39.742476° N, 105.1786° W, 1830.14 m,
  // 820 mbar, 11 °C, ΔT = 67 s: topocentric zenith 50.11162° (with refraction), azimuth 194.34024°.
  const UtcTime t = parse_utc("2003-10-17T12:30:30-07:00");
  EXPECT_EQ(t.hour, 19);
  Observer o;
  o.lat_deg = 39.742476;
  o.lon_deg = -105.1786;
  o.height_m = 1830.14;
  o.pressure_hpa = 820;
  o.temperature_c = 11;
  o.delta_t_s = 67;
  const SunPosition e = sun_position_erfa(t, o);
  EXPECT_NEAR(90 - e.elevation_deg, 50.11162, 0.01);
  EXPECT_NEAR(e.azimuth_deg, 194.34024, 0.01);
  // The paper's formulas: within a few tenths of a degree (no refraction, no nutation).
  const SunPosition p = sun_position_paper(t, o);
  EXPECT_NEAR(90 - p.elevation_deg, 50.11162, 0.3);
  EXPECT_NEAR(p.azimuth_deg, 194.34024, 0.3);
  EXPECT_GT(std::fabs(p.azimuth_deg - 194.34024), std::fabs(e.azimuth_deg - 194.34024));
}

TEST(Sun, BadTimesAndPlaces) {
  EXPECT_THROW(parse_utc("yesterday"), Error);
  EXPECT_THROW(parse_utc("2026-13-01T00:00:00Z"), Error);
  // Each is refused with a reason, never read as a date left half set.
  for (const char* bad : {"2026-02-31T10:00:00Z", "2025-02-29T10:00:00Z", "2026-06-21T10:00:00+99:99",
                          "0-4-1T6:8:1+133333333", "-2147483648-01-01T00:00:00Z", "2026-06-21T10:00:00+05:30junk",
                          "2026-06-21T10:00:00Zjunk", "2026-06-21T10:00:00+15:00"})
    EXPECT_THROW(parse_utc(bad), Error) << bad;
  EXPECT_EQ(parse_utc("2024-02-29T10:00:00Z").day, 29);  // a leap day
  EXPECT_EQ(parse_utc("2026-06-21T10:00:00+0530").hour, 4);
  EXPECT_EQ(parse_utc("2026-06-21T10:00:00-02").hour, 12);
  UtcTime unset_month;
  unset_month.month = 0;
  EXPECT_THROW(sun_position_paper(unset_month, Observer{}), Error);
  EXPECT_THROW(sun_position_erfa(unset_month, Observer{}), Error);
  Observer o;
  o.lat_deg = 95;
  EXPECT_THROW(sun_position_erfa(parse_utc("2026-06-21T10:00:00Z"), o), Error);
}

TEST(Stokes, FourImagesAndMosaicRecoverTheRenderedField) {
  const SunPosition sun{135, 35};
  RayleighSkyParams p;
  p.dop_noise = 0;
  const PolarizerImages im = render_polarized_sky(kSky, sun, 20, {0, 0}, p);
  const StokesImage a = stokes_from_four(im.i0, im.i45, im.i90, im.i135);
  const StokesImage b = stokes_from_mosaic(im.mosaic);
  ASSERT_EQ(a.aop_rad.size(), b.aop_rad.size());
  EXPECT_EQ(b.pixel_pitch, 2);
  EXPECT_LT(cv::norm(a.aop_rad, b.aop_rad, cv::NORM_INF), 1e-6);
  // At the zenith (image centre, level) the E-vector is perpendicular to the solar meridian.
  const double dop_c = a.dop.at<float>(64, 80);
  EXPECT_GT(dop_c, 0.3);
  EXPECT_GT(cv::countNonZero(a.valid), int(0.9 * a.valid.total()));
}

// The SIMD lanes and the scalar tail give the definitions pixel for pixel: widths that leave a
// tail, dark and saturated pixels, both layouts.
TEST(Stokes, EveryPixelMatchesTheDefinitions) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> level(0, 255);
  for (int width : {37, 16, 5}) {
    cv::Mat im[4];  // 0°, 45°, 90°, 135°
    for (cv::Mat& m : im) {
      m.create(6, width, CV_8U);
      for (int i = 0; i < int(m.total()); ++i) m.data[i] = uint8_t(level(rng));
    }
    cv::Mat mosaic(12, 2 * width, CV_8U);  // row 0 = 90°, 45°; row 1 = 135°, 0°
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < width; ++x) {
        mosaic.at<uint8_t>(2 * y, 2 * x) = im[2].at<uint8_t>(y, x);
        mosaic.at<uint8_t>(2 * y, 2 * x + 1) = im[1].at<uint8_t>(y, x);
        mosaic.at<uint8_t>(2 * y + 1, 2 * x) = im[3].at<uint8_t>(y, x);
        mosaic.at<uint8_t>(2 * y + 1, 2 * x + 1) = im[0].at<uint8_t>(y, x);
      }
    const StokesParams p;
    for (const StokesImage& st : {stokes_from_four(im[0], im[1], im[2], im[3], p), stokes_from_mosaic(mosaic, p)}) {
      double rho2 = 0;
      int n = 0;
      for (int y = 0; y < 6; ++y)
        for (int x = 0; x < width; ++x) {
          const int a = im[0].at<uint8_t>(y, x), b = im[1].at<uint8_t>(y, x), c = im[2].at<uint8_t>(y, x),
                    d = im[3].at<uint8_t>(y, x);
          const float i = 0.5f * float(a + b + c + d), q = float(a - c), u = float(b - d);
          const bool ok = std::min({a, b, c, d}) > p.min_level && std::max({a, b, c, d}) < p.max_level;
          ASSERT_EQ(st.I.at<float>(y, x), i) << width << " " << x;
          ASSERT_EQ(st.Q.at<float>(y, x), q) << width << " " << x;
          ASSERT_EQ(st.U.at<float>(y, x), u) << width << " " << x;
          ASSERT_EQ(st.dop.at<float>(y, x), i > 0 ? std::sqrt(q * q + u * u) / i : 0.f) << width << " " << x;
          ASSERT_EQ(st.valid.at<uint8_t>(y, x), ok ? 255 : 0) << width << " " << x;
          rho2 += ok ? double((a + c) - (b + d)) * ((a + c) - (b + d)) : 0;
          n += ok;
        }
      EXPECT_NEAR(st.qu_noise, n ? std::sqrt(0.5 * rho2 / n) : 0, 1e-9) << width;
    }
  }
}

TEST(Stokes, BadInputs) {
  cv::Mat a(10, 10, CV_8U, cv::Scalar(100)), b(10, 12, CV_8U, cv::Scalar(100));
  EXPECT_THROW(stokes_from_four(a, a, b, a), Error);
  EXPECT_THROW(stokes_from_four(a, a, cv::Mat(), a), Error);
  EXPECT_THROW(stokes_from_mosaic(cv::Mat(1, 1, CV_8U)), Error);
  // A saturated sky: no valid pixel, no heading (and a reason), never a guess.
  cv::Mat white(40, 40, CV_8U, cv::Scalar(255));
  const StokesImage s = stokes_from_four(white, white, white, white);
  EXPECT_EQ(cv::countNonZero(s.valid), 0);
  const HeadingResult h = estimate_heading(s, sky_camera_from_hfov({40, 40}, 90), {100, 40}, {0, 0});
  EXPECT_FALSE(h.has_heading);
  EXPECT_NE(h.reason.find("saturated"), std::string::npos) << h.reason;
}

TEST(Heading, NightGivesNoHeading) {
  const PolarizerImages im = render_polarized_sky(kSky, {100, 30}, 0, {0, 0});
  const HeadingResult h = estimate_heading(stokes_from_four(im.i0, im.i45, im.i90, im.i135), kSky, {100, -5}, {0, 0});
  EXPECT_FALSE(h.has_heading);
  EXPECT_NE(h.reason.find("below the horizon"), std::string::npos);
}

TEST(Heading, TiltCompensationOnRenderedSkies) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  double se = 0, su = 0;
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    const SunPosition sun{360 * u(rng), 10 + 60 * u(rng)};
    const double heading = 360 * u(rng);
    // Tilt of 30° in a random direction.
    const double dir = 2 * CV_PI * u(rng);
    const Attitude att{30 * std::cos(dir), 30 * std::sin(dir)};
    RayleighSkyParams p;
    p.seed = uint64_t(i) + 1;  // DoP noise 2 %
    const PolarizerImages im = render_polarized_sky(kSky, sun, heading, att, p);
    const HeadingResult h = estimate_heading(stokes_from_four(im.i0, im.i45, im.i90, im.i135), kSky, sun, att);
    ASSERT_TRUE(h.has_heading) << h.reason;
    EXPECT_GE(h.heading_deg, 0);
    EXPECT_LT(h.heading_deg, 360);
    const double e = std::remainder(h.heading_deg - heading, 360.0),
                 eu = std::remainder(h.heading_uncompensated_deg - heading, 360.0);
    se += e * e;
    su += eu * eu;
    EXPECT_LT(h.residual_deg, 5.0);
  }
  const double rmse = std::sqrt(se / n), rmse_u = std::sqrt(su / n);
  EXPECT_LE(rmse, 0.3);
  EXPECT_LE(rmse, 0.1 * rmse_u) << "compensation must remove at least 90 % of the tilt error";
}

TEST(Heading, LevelSkyAllHeadingsNoAmbiguity) {
  // The 180° ambiguity of the AoP is resolved by the known sun, at every heading.
  for (double heading : {0.0, 45.0, 179.0, 181.0, 270.0, 359.0}) {
    const SunPosition sun{200, 40};
    const PolarizerImages im = render_polarized_sky(kSky, sun, heading, {0, 0});
    const HeadingResult h = estimate_heading(stokes_from_mosaic(im.mosaic), kSky, sun, {0, 0});
    ASSERT_TRUE(h.has_heading);
    EXPECT_LT(std::fabs(std::remainder(h.heading_deg - heading, 360.0)), 0.5) << heading;
    EXPECT_LT(std::fabs(std::remainder(h.heading_uncompensated_deg - heading, 360.0)), 0.5) << heading;
  }
}

namespace {
struct SkyRun {
  double rmse = 0, within1 = 0, within2 = 0, median_sigma = 0, worst_in_sigmas = 0;
  int answered = 0;
};
// Random skies (sun elevation in [el_lo, el_hi], tilt up to 30° in any direction, DoP noise 2 %),
// solved with `method`; errors against the rendered heading.
SkyRun run_skies(HeadingMethod method, RayleighSkyParams sky, double el_lo, double el_hi, int n, uint32_t seed,
                 int pixel_step = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  HeadingParams hp;
  hp.method = method;
  hp.pixel_step = pixel_step;
  SkyRun r;
  double se = 0;
  std::vector<double> sigmas;
  for (int i = 0; i < n; ++i) {
    const SunPosition sun{360 * u(rng), el_lo + (el_hi - el_lo) * u(rng)};
    const double heading = 360 * u(rng), dir = 2 * CV_PI * u(rng), tilt = 30 * u(rng);
    const Attitude att{tilt * std::cos(dir), tilt * std::sin(dir)};
    sky.seed = seed * 100 + uint64_t(i);
    const PolarizerImages im = render_polarized_sky(kSky, sun, heading, att, sky);
    const HeadingResult h = estimate_heading(stokes_from_mosaic(im.mosaic), kSky, sun, att, hp);
    EXPECT_TRUE(std::isfinite(h.heading_sigma_deg) && h.heading_sigma_deg > 0) << "sky " << i;
    if (!h.has_heading) {
      EXPECT_EQ(h.reason_code, Reason::kHeadingUncertain) << h.reason;
      continue;
    }
    const double e = std::fabs(std::remainder(h.heading_deg - heading, 360.0));
    se += e * e;
    r.within1 += e <= h.heading_sigma_deg;
    r.within2 += e <= 2 * h.heading_sigma_deg;
    r.worst_in_sigmas = std::max(r.worst_in_sigmas, e / h.heading_sigma_deg);
    sigmas.push_back(h.heading_sigma_deg);
    ++r.answered;
  }
  if (r.answered > 0) {
    r.rmse = std::sqrt(se / r.answered);
    r.within1 /= r.answered;
    r.within2 /= r.answered;
    std::nth_element(sigmas.begin(), sigmas.begin() + long(sigmas.size() / 2), sigmas.end());
    r.median_sigma = sigmas[sigmas.size() / 2];
  }
  return r;
}
}  // namespace

// Issue "heading from the whole sky": every polarized pixel at once is several times more
// accurate than the scan of seed 001 on a grid of pixels, and its 1σ holds the errors.
TEST(Heading, TheSunVectorFromEveryPixelBeatsTheScanAndItsSigmaHolds) {
  const SkyRun sv = run_skies(HeadingMethod::kSunVector, {}, 10, 70, 24, 3);
  const SkyRun scan = run_skies(HeadingMethod::kScan, {}, 10, 70, 24, 3);
  ASSERT_EQ(sv.answered, 24);
  EXPECT_LE(sv.rmse, 0.1);
  EXPECT_LE(sv.rmse, 0.5 * scan.rmse) << "scan " << scan.rmse;
  EXPECT_GE(sv.within1, 0.4);
  EXPECT_LE(sv.within1, 0.9);
  EXPECT_GE(sv.within2, 0.8);
}

// Every third row and column (a ninth of the pixels, read in strided lanes with a scalar tail):
// the heading is noisier, and its σ says so and still holds it.
TEST(Heading, APixelStepTradesNoiseForTimeAndItsSigmaFollows) {
  const SkyRun all = run_skies(HeadingMethod::kSunVector, {}, 10, 70, 16, 6);
  const SkyRun third = run_skies(HeadingMethod::kSunVector, {}, 10, 70, 16, 6, 3);
  ASSERT_EQ(third.answered, 16);
  EXPECT_LE(third.rmse, 0.2);
  EXPECT_GT(third.median_sigma, 1.5 * all.median_sigma);
  EXPECT_GE(third.within2, 0.75);
}

// Clouds (unpolarized, 30 % of the image), the sun's saturated disc and glare in the frame, and
// the DoP of multiple scattering with its neutral points: the robust weights and the masks keep
// the heading within the 0.3°.
TEST(Heading, CloudsGlareAndMultipleScatteringAreOutvoted) {
  RayleighSkyParams real;
  real.cloud_cover = 0.3;
  real.sun_disc = true;
  real.multiple_scattering = true;
  const SkyRun r = run_skies(HeadingMethod::kSunVector, real, 10, 70, 16, 4);
  ASSERT_GE(r.answered, 15);
  EXPECT_LE(r.rmse, 0.3);
  EXPECT_LE(r.worst_in_sigmas, 4.0);
}

// A sun near the zenith leaves the azimuth of the sun vector ill defined: the 1σ grows with it, and
// no heading is off by more than a few of its σ (or there is none, with the reason).
TEST(Heading, ASunNearTheZenithGivesAWideSigmaNeverAConfidentError) {
  const SkyRun high = run_skies(HeadingMethod::kSunVector, {}, 86, 89.5, 16, 5);
  const SkyRun mid = run_skies(HeadingMethod::kSunVector, {}, 35, 45, 16, 5);
  EXPECT_GT(high.median_sigma, 4 * mid.median_sigma);
  EXPECT_LE(high.worst_in_sigmas, 4.0);
}

// σ of Q and U from the images' own redundancy: the renderer's noise (σ_Q = dop_noise × mean I)
// and the 8-bit quantisation.
TEST(Stokes, TheQuNoiseIsMeasuredFromTheImages) {
  for (double noise : {0.01, 0.04}) {
    RayleighSkyParams p;
    p.dop_noise = noise;
    const PolarizerImages im = render_polarized_sky(kSky, {120, 40}, 30, {0, 0}, p);
    const StokesImage st = stokes_from_four(im.i0, im.i45, im.i90, im.i135);
    const double mean_i = cv::mean(st.I)[0], expected = std::hypot(noise * mean_i, std::sqrt(2.0 / 12));
    EXPECT_NEAR(st.qu_noise, expected, 0.2 * expected) << "DoP noise " << noise;
  }
}
