// horizon heading's arguments and runner, for the fuzz targets.
#pragma once

#include "horizon/polar.hpp"

#include <cmath>
#include <string>

namespace horizon::cli {

struct HeadingArgs {
  std::string i0, i45, i90, i135, mosaic;  // the polarizer images, or one mosaic
  std::string time;                        // ISO 8601 UTC (parse_utc)
  std::string batch;                       // a batch CSV instead of the single-frame fields
  std::string out = "-";                   // the batch output CSV ("-": stdout)
  std::string camera_file;                 // ROS camera_info or Kalibr YAML; empty: from hfov
  std::string sun_model = "erfa";          // "erfa" or "paper" (parsed by the CLI)
  double lat = std::nan(""), lon = std::nan(""), roll = 0, pitch = 0, hfov = 90, height = 0;  // deg, m
  double pressure = 1013.25, temperature = 15;                                                // hPa, °C: refraction
  std::string truth;     // simulate --sky's truth.csv, for the RMSE and the error tables
  HeadingParams params;  // the method and --max-sigma
};

// One frame, or every row of `batch`: the CSV on `out`, a reason on stderr for each row without a
// heading. Returns the exit status: 0, or 1 when some row has no heading.
int run_heading(const HeadingArgs& a);

}  // namespace horizon::cli
