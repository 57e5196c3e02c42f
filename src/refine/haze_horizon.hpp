// Beyond the papers: the horizon inside aerial haze, from the shape of the haze.
//
// Koschmieder's law: ground at range t is seen as L_h + (G − L_h)·exp(−β·t), L_h the horizon's
// (air-light) luminance. From a height h, the ground s pixels below the horizon (focal length f)
// lies at t ≈ h·f / s, so the grey level along the horizon's normal is
//     I(s) = a + b·exp(−κ / s)   (s > 0, ground),   κ = β·h·f (pixels),
// and continues into the sky as a + c·(−s) (the sky's own gradient). In thick haze the ground's
// contrast only returns tens of pixels below the horizon, so an edge found where the profile
// leaves the sky level lies that far too low. Here the mean profile across the line (every
// column of the line averaged, so the fields' texture averages out) is fitted by this model over
// a grid of horizon offsets s0 and scales κ, with a, b, c by least squares, and the line moves
// to the best s0. The move is kept only where the model explains the profile and the haze is
// real (κ above a few pixels); a sharp edge fits κ ≈ 0 and stays where it is.
//
// The edge found in haze lies where the ground's contrast returns, and with the fields' contrast
// that depth varies along the line: the line is low and turned, and a mean profile across a
// turned line blurs the knee at the horizon. So, once moved, the line is turned about its
// chord's middle and its place searched again further toward the sky, κ kept, and the turn and
// place whose fit leaves the least residual over every pixel sampled are kept. That search reads
// the ground only to κ below the line, where the haze sets the grey level (the ground's contrast
// is at most e^−1 of its own there): further down the ground's own texture, such as field edges
// or a sea's wave streaks, would set the turn.
//
// From high up in thick haze κ = β·h·f is large (~120 px from 300 m in 3 km haze), the ground
// fades into the air-light over that depth, and the sky mask may take in the fogged band: the
// line then lies far under the horizon, beyond the placing fit's window. In daylight the
// air-light is the brightest level along the normal (the sky darkens upward, the ground
// downward), so the line first climbs the mean profile to its first ridge, and the fit is made
// from there with κ up to ridge_max_kappa_fraction × the ground run. A band climbed through must
// be haze, uniform along the line: its pixels' spread along the line stays within
// ridge_spread_ratio × the sky's above the ridge, which clutter (a skyline's blocks) or clouds
// do not. On the dehazed pass (`both_ways`) the ridge is always sought; on the first pass only
// beyond the placing fit's reach (max_shift_fraction), which its own fit covers. A ridge that far
// up may also be a sky's own bright band above a horizon found where it is, which passes the
// uniformity test too, so there the two places are weighed against each other: the fit from the
// ridge and the fit from the line as found, each at its own (s0, κ), on the same samples across
// the line. Fogged ground returns its contrast slowly, which only the ridge's large κ explains; a
// horizon found where it is is a step, which only the line's fit explains. The ridge is taken
// only where its fit leaves the smaller residual; where the model does not fit from the ridge,
// from the line as found.
//
// Clutter on the skyline (blocks, crowns) seen from low down makes the mean profile brighten
// through its top to the sky as a fogged band's does, and the fit may place the horizon on that
// top. Sky never shows below the horizon, and in haze the fogged ground only nears the sky's level
// close to the horizon, so a placed line is kept only where, at the depths under it whose mean
// has left the sky's level, hardly any pixel is as bright as the sky (`max_sky_below`); between
// the blocks of a skyline under its top, sky shows. Otherwise the line stays as found.
#pragma once

#include "horizon/detector.hpp"
#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace horizon::refine {

struct HazeHorizonResult {
  bool moved = false;
  double shift_px = 0;  // toward the sky, at the chord's middle
  double turn_deg = 0;  // the turn of the line about its chord's middle (the knee search)
  double kappa_px = 0;
  double r2 = 0;
  double sigma_px = 0;  // 1σ of the horizon's place along the normal (Δχ² = 1 over the offsets)
};

struct HazeHorizonWorkspace {  // reused across frames
  std::vector<double> sum, sumsq, count, above, profile, exp_k, sse_at;
  std::vector<double> prefix;         // running sums of the sky side's terms, 5 per sample
  std::vector<double> weight, level;  // per sample: 1 and the level where valid, else 0
  std::vector<double> spread;         // the sky's spreads above a ridge or a placed line
  std::vector<double> shares;         // per depth under a placed line: the share as bright as the sky
  double exp_kappa = -1;              // the κ exp_k holds
};

// `gray8`: the input frame's grey image; `line`: the horizon found (sky positive). Returns the
// fit; `line` is moved toward the sky when the result says so (either way with `both_ways`, the
// dehazed pass), from the air-light's ridge where one is taken (see above).
HazeHorizonResult place_in_haze(const cv::Mat& gray8, Line& line, const HazeHorizonParams& params,
                                HazeHorizonWorkspace& ws, bool both_ways = false);

}  // namespace horizon::refine
