// Angle constants and conversions, written once for the whole project, and the attitude pair. Header-only, no
// dependencies: the filters, the geometry, the simulator and the CLI all use it.
#pragma once

#include <algorithm>
#include <cmath>

namespace horizon {

inline constexpr double kPi = 3.14159265358979323846;
// Multiplying by these is one rounding; rad_to_deg / deg_to_rad below multiply and divide (two).
// Each call site keeps the form its results were computed with.
inline constexpr double kDegPerRad = 180.0 / kPi;
inline constexpr double kRadPerDeg = kPi / 180.0;

inline constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }
inline constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }

// An angle in degrees wrapped to (−180, 180].
inline double wrap_deg_180(double deg) {
  deg = std::fmod(deg, 360.0);
  if (deg <= -180) deg += 360;
  if (deg > 180) deg -= 360;
  return deg;
}

// A direction's angle in degrees folded into (−90, 90] (a line has no sense of direction).
inline double fold_deg_90(double deg) {
  while (deg <= -90) deg += 180;
  while (deg > 90) deg -= 180;
  return deg;
}

// Roll and pitch of the body in degrees: roll in (−180, 180] (> 0 right wing down), pitch in
// [−90, 90] (> 0 nose up), of body FRD in world NED with R_wb = Rz(yaw)·Ry(pitch)·Rx(roll).
struct Attitude {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
};

// The orientation difference of two undirected lines in degrees, in [0, 90].
inline double angle_diff_deg(double a_deg, double b_deg) {
  const double d = std::fmod(std::fabs(a_deg - b_deg), 180.0);
  return std::min(d, 180.0 - d);
}

}  // namespace horizon
