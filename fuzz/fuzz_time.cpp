// The time parser and the two sun models: a finite sun in range for every time that parses, or
// horizon::Error.
#include "fuzz_util.hpp"

#include "horizon/error.hpp"
#include "horizon/polar.hpp"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace horizon;
  UtcTime t;
  try {
    t = parse_utc(fuzz::as_text(data, size));
  } catch (const Error&) { return 0; }
  FUZZ_CHECK(t.month >= 1 && t.month <= 12 && t.day >= 1 && t.day <= 31);
  FUZZ_CHECK(t.hour >= 0 && t.hour <= 23 && t.minute >= 0 && t.minute <= 59);
  FUZZ_CHECK(std::isfinite(t.second) && t.second >= 0 && t.second < 61);
  Observer o;
  o.lat_deg = 45;
  o.lon_deg = 5;
  for (const bool paper : {false, true}) {
    try {
      const SunPosition s = paper ? sun_position_paper(t, o) : sun_position_erfa(t, o);
      FUZZ_CHECK(std::isfinite(s.azimuth_deg) && s.azimuth_deg >= 0 && s.azimuth_deg < 360);
      FUZZ_CHECK(std::isfinite(s.elevation_deg) && std::fabs(s.elevation_deg) <= 90.5);
    } catch (const Error&) {  // a date the model cannot take (outside ERFA's years): refused
    }
  }
  return 0;
}
