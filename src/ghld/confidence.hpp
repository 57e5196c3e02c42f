// Beyond the paper: the evidence behind a GHLD line and the confidence computed from it.
//
// The paper gives no confidence. Ours is either the product of the evidence factors (the
// `raw` form: sky score × support × smoothness × sharpness, halved against the prior) or a
// logistic model over the evidence, fitted so that it reads as the probability that the line
// passes (angle error < 5° and |Δρ| < 5 % of the height): see ConfidenceParams in ghld.hpp and
// docs/confidence.md.
#pragma once

#include "horizon/ghld.hpp"
#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <array>

namespace horizon::ghld {

// 1 when the sky side is at most two thirds as textured as the ground side, falling to 0 when
// they are alike (mean absolute neighbour difference of `gray8` inside vs. outside `sky_mask`).
double smoothness_factor(const cv::Mat& gray8, const cv::Mat& sky_mask);

// The geometric evidence of a line against its boundary points, in the frame `image`:
// sky_fraction (share of the frame on the line's sky side), residual (median |distance| of the
// points / height) and span (their extent along the line / the line's chord in the frame).
void measure_line_geometry(const Line& line, const std::vector<cv::Point2d>& boundary_px, cv::Size image,
                           LineEvidence& ev);

// The model's inputs, in the order of ConfidenceParams::weights (documented there).
std::array<double, kConfidenceFeatures> confidence_features(const LineEvidence& ev);

// The confidence in [0, 1] from the evidence.
double confidence_from_evidence(const LineEvidence& ev, const ConfidenceParams& p);

}  // namespace horizon::ghld
