// horizon compare's reading and matching, apart from its printing, for the fuzz targets.
#pragma once

#include "horizon/tracker.hpp"

#include <array>
#include <string>
#include <vector>

namespace horizon::cli {

struct CompareArgs {
  std::string pred, ref, plot;  // no plot unless asked
  double fps = 0;               // frame rate for rows without t_s (0: none)
  KalmanParams kalman;
};

// The prediction rows matched to the reference rows, replayed through two trackers; index 0 of
// roll/pitch is the raw measurement, 1 the Kalman, 2 the Gaussian, 3 the file's own roll_deg.
struct Series {
  std::vector<double> t, ref_roll, ref_pitch, roll[4], pitch[4];  // s, deg; NaN where none
  std::vector<bool> has;
  std::vector<double> roll_sigma_written, pitch_sigma_written;  // the file's own 1σ columns; NaN where none
  bool filtered = false;  // the prediction file was filtered (it has roll_raw_deg)
};

// Reads both tables (CSV) and matches them by frame, else by the nearest t_s within 20 ms.
// Throws horizon::Error naming the file, line and column of any cell that is not a number.
Series read_series(const CompareArgs& a, const TrackerParams& kalman, const TrackerParams& gaussian);

// Seed 000's Table I layout on stdout: mean and variance of the raw, Kalman and Gaussian errors.
// Returns the raw error σ (roll, pitch), deg.
std::array<double, 2> print_error_table(const Series& s);

}  // namespace horizon::cli
