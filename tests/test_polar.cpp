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
