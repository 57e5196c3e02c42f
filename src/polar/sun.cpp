// The sun's position: ERFA (the default) and seed 001's formulas (Section 3).
#include "horizon/angles.hpp"
#include "horizon/polar.hpp"

#include <erfa.h>
#include <erfam.h>

#include <cmath>
#include <cstdio>
#include <cstring>

namespace horizon {

namespace {
bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }
int day_of_year(int y, int m, int d) {
  static const int cum[12] = {0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334};
  return cum[m - 1] + d + (m > 2 && leap(y) ? 1 : 0);
}
int days_in_month(int y, int m) {
  static const int days[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return days[m - 1] + (m == 2 && leap(y) ? 1 : 0);
}
bool valid_utc(const UtcTime& t) {
  return t.year >= 1 && t.year <= 9999 && t.month >= 1 && t.month <= 12 && t.day >= 1 &&
         t.day <= days_in_month(t.year, t.month) && t.hour >= 0 && t.hour <= 23 && t.minute >= 0 && t.minute <= 59 &&
         t.second >= 0 && t.second < 61;
}
}  // namespace

UtcTime parse_utc(const std::string& s) {
  UtcTime t;
  int n = 0;
  char tz[16] = {0};
  const int got =
      std::sscanf(s.c_str(), "%d-%d-%dT%d:%d:%lf%n", &t.year, &t.month, &t.day, &t.hour, &t.minute, &t.second, &n);
  if (got != 6) throw Error("time '" + s + "': expected ISO 8601 UTC like 2026-06-21T10:00:00Z");
  std::snprintf(tz, sizeof tz, "%s", s.c_str() + n);
  double offset_h = 0;
  if (tz[0] == 'Z' || tz[0] == '\0') {
    if (tz[0] == 'Z' && tz[1] != '\0') throw Error("time '" + s + "': text after the Z");
  } else if (tz[0] == '+' || tz[0] == '-') {
    // ±hh:mm, ±hhmm or ±hh; real offsets run from −12:00 to +14:00.
    int hh = -1, mm = 0, used = 0;
    const char* o = tz + 1;
    const bool parsed = (std::sscanf(o, "%2d:%2d%n", &hh, &mm, &used) == 2 && o[used] == '\0') ||
                        (std::strlen(o) == 4 && std::sscanf(o, "%2d%2d%n", &hh, &mm, &used) == 2 && o[used] == '\0') ||
                        (std::strlen(o) == 2 && std::sscanf(o, "%2d%n", &hh, &used) == 1 && o[used] == '\0');
    if (!parsed || hh < 0 || hh > 14 || mm < 0 || mm > 59 || hh * 60 + mm > 14 * 60)
      throw Error("time '" + s + "': bad UTC offset (expected ±hh:mm within ±14:00)");
    offset_h = (tz[0] == '+' ? 1 : -1) * (hh + mm / 60.0);
  } else {
    throw Error("time '" + s + "': expected Z or an offset after the seconds");
  }
  if (!valid_utc(t))
    throw Error("time '" + s + "': a field is out of range (year 1-9999, a day of that month, hh:mm:ss)");
  if (offset_h != 0) {  // to UTC through ERFA's calendar
    double d1, d2;
    if (eraDtf2d("UTC", t.year, t.month, t.day, t.hour, t.minute, t.second, &d1, &d2) < 0)
      throw Error("time '" + s + "': not a valid date");
    d2 -= offset_h / 24.0;
    int iy, im, id, ihmsf[4];
    if (eraD2dtf("UTC", 3, d1, d2, &iy, &im, &id, ihmsf) < 0) throw Error("time '" + s + "': not a valid date");
    t = {iy, im, id, ihmsf[0], ihmsf[1], ihmsf[2] + ihmsf[3] / 1000.0};
  }
  return t;
}

void Observer::validate() const {
  if (!std::isfinite(lat_deg) || lat_deg < -90 || lat_deg > 90)
    throw Error("observer: latitude must be in [-90, 90] degrees");
  if (!std::isfinite(lon_deg) || lon_deg < -180 || lon_deg > 360)
    throw Error("observer: longitude must be in [-180, 360] degrees");
  if (!std::isfinite(height_m) || !std::isfinite(pressure_hpa) || pressure_hpa < 0 || !std::isfinite(temperature_c))
    throw Error("observer: height, pressure (>= 0) and temperature must be finite");
}

SunPosition sun_position_erfa(const UtcTime& t, const Observer& o) {
  o.validate();
  if (!valid_utc(t)) throw Error("sun: the UTC time has a field out of range");
  double u1, u2, tai1, tai2, tt1, tt2;
  if (eraDtf2d("UTC", t.year, t.month, t.day, t.hour, t.minute, t.second, &u1, &u2) < 0)
    throw Error("sun: invalid UTC date");
  eraUtctai(u1, u2, &tai1, &tai2);
  eraTaitt(tai1, tai2, &tt1, &tt2);
  // With ΔT given (NREL SPA's convention: UT1 = UTC, TT = UT1 + ΔT), the ephemeris is read at
  // that TT; otherwise at TT from the leap seconds. Earth rotation uses UT1 = UTC either way.
  if (std::isfinite(o.delta_t_s)) {
    tt1 = u1;
    tt2 = u2 + o.delta_t_s / ERFA_DAYSEC;
  }
  // The Sun's barycentric position: Earth barycentric − Earth heliocentric (au, BCRS).
  double pvh[2][3], pvb[2][3];
  eraEpv00(tt1, tt2, pvh, pvb);
  double sun[3] = {pvb[0][0] - pvh[0][0], pvb[0][1] - pvh[0][1], pvb[0][2] - pvh[0][2]};
  const double dist_au = std::sqrt(sun[0] * sun[0] + sun[1] * sun[1] + sun[2] * sun[2]);
  double ra, dec;
  eraC2s(sun, &ra, &dec);
  ra = eraAnp(ra);
  // As a "catalogue" source at that place with its parallax: eraAtco13 then moves it to the
  // observer exactly (space motion and parallax), and applies light time, aberration, precession,
  // nutation, Earth rotation and refraction.
  const double px_arcsec = ERFA_DR2AS / dist_au;
  const double dut1 = 0.0;  // UT1 − UTC: below 0.9 s by definition; not known here
  double aob, zob, hob, dob, rob, eo;
  const int rc =
      eraAtco13(ra, dec, 0, 0, px_arcsec, 0, u1, u2, dut1, o.lon_deg * kRadPerDeg, o.lat_deg * kRadPerDeg, o.height_m,
                0, 0, o.pressure_hpa, o.temperature_c, 0.0, 0.55, &aob, &zob, &hob, &dob, &rob, &eo);
  if (rc < 0) throw Error("sun: ERFA could not compute the position (unacceptable date)");
  SunPosition s;
  s.azimuth_deg = eraAnp(aob) * kDegPerRad;
  s.elevation_deg = 90.0 - zob * kDegPerRad;
  return s;
}

SunPosition sun_position_paper(const UtcTime& t, const Observer& o) {
  o.validate();
  if (!valid_utc(t)) throw Error("sun: the UTC time has a field out of range");
  const double hours = t.hour + t.minute / 60.0 + t.second / 3600.0;
  // Day angle θ with the day of year D (plus the time of day, in days) and the 1985 equinox term.
  const double D = day_of_year(t.year, t.month, t.day) + hours / 24.0;
  const double D0 = 79.6764 + 0.2422 * (t.year - 1985) - std::trunc((t.year - 1985) / 4.0);
  const double th = 2 * kPi * (D - D0) / 365.2422;
  const double decl = 0.3723 + 23.2567 * std::sin(th) + 0.1149 * std::sin(2 * th) - 0.1712 * std::sin(3 * th) -
                      0.758 * std::cos(th) + 0.3656 * std::cos(2 * th) + 0.0201 * std::cos(3 * th);  // degrees
  const double Et = 0.0028 - 1.9857 * std::sin(th) + 9.9059 * std::sin(2 * th) - 7.0924 * std::cos(th) -
                    0.6882 * std::cos(2 * th);       // minutes
  const double Sd = hours + o.lon_deg / 15.0;        // local mean solar time, hours
  const double St = Sd + Et / 60.0;                  // true solar time
  const double w = 15.0 * (St - 12.0) * kRadPerDeg;  // hour angle, positive in the afternoon
  const double phi = o.lat_deg * kRadPerDeg, d = decl * kRadPerDeg;
  const double sin_h = std::sin(phi) * std::sin(d) + std::cos(phi) * std::cos(d) * std::cos(w);
  SunPosition s;
  s.elevation_deg = std::asin(std::clamp(sin_h, -1.0, 1.0)) * kDegPerRad;
  const double az =
      std::atan2(-std::cos(d) * std::sin(w), std::sin(d) * std::cos(phi) - std::cos(d) * std::cos(w) * std::sin(phi));
  s.azimuth_deg = std::fmod(az * kDegPerRad + 360.0, 360.0);
  return s;
}

}  // namespace horizon
