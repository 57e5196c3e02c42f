// Attitude over time without a camera: the tracker alone (target horizon, no OpenCV in its
// header), fed detections at 30 fps with a gap, as a flight controller bridge would feed it.
#include <horizon/tracker.hpp>

#include <cmath>
#include <cstdio>
#include <optional>

int main() {
  horizon::TrackerParams params;  // second-order Kalman filter per angle, consistency gate
  params.filter = horizon::Filter::kKalman;
  horizon::Tracker tracker(params);
  int with_attitude = 0;
  double worst_deg = 0;
  for (int frame = 0; frame < 90; ++frame) {
    const double t_s = frame / 30.0;
    const horizon::Attitude truth{20.0 * std::sin(t_s), 5.0 * std::cos(t_s)};
    std::optional<horizon::Attitude> measured = truth;
    if (frame >= 40 && frame < 43) measured.reset();  // three frames without a horizon
    const horizon::TrackerOutput out = tracker.update(t_s, measured);
    if (!out.has_attitude) continue;
    ++with_attitude;
    worst_deg = std::fmax(worst_deg, std::fabs(out.attitude.roll_deg - truth.roll_deg));
  }
  std::printf("%d of 90 frames with an attitude, largest roll error %.3f°\n", with_attitude, worst_deg);
  return with_attitude >= 87 && worst_deg < 1.0 ? 0 : 1;
}
