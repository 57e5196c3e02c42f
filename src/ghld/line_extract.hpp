// GHLD stage 3: horizon line extraction (Section III-D, Algorithm 1 of seed 000).
//
//   1. contours of the sky component, holes dropped (contours with a parent), the points on the
//      image border removed;
//   2. the remaining boundary labelled 8-connected, the largest part kept (spurious ones out;
//      beyond the paper, a sky band's other side may be asked for: BoundaryPart);
//   3. LSD on the binary sky mask, segments kept where they lie in the band around that boundary;
//   4. angle A, length L and midpoint (mx, my) per segment;
//   5. angle clustering: every segment's angle is a centre; segment q joins centre p when
//      |A_p − A_q| < A_thr and adds (1 − |A_p − A_q| / (2·A_thr))·L_q to its score;
//   6. the best-scoring cluster is the candidate set; RANSAC removes its outliers;
//   7. the length-weighted angle and point give the line.
// Beyond the paper (off in the paper preset): an optional refinement that fits the line by total
// least squares to the boundary points within a shrinking band of the step-7 line. The labels of
// the usual datasets are least-squares fits to the sky boundary, and the boundary points carry
// more information than the few LSD segments.
#pragma once

#include "horizon/ghld.hpp"

#include "geometry/line_fit.hpp"
#include "ghld/lsd.hpp"
#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace horizon::ghld {

// Buffers reused across frames: at a steady frame size the stage allocates nothing.
struct LineWorkspace {
  LsdWorkspace lsd;
  cv::Mat boundary, filled;    // CV_8U, mask size
  cv::Mat band_kernel;         // step 3's elliptic neighbourhood
  std::vector<int> stack;      // flood fills
  std::vector<cv::Vec4f> raw;  // LSD output
  std::vector<double> angle_deg, length;
  std::vector<cv::Point2d> mid;
  std::vector<int> idx;
  BandFitWorkspace band_fit;  // the refinement beyond the paper
};

struct LineResult {
  bool found = false;
  Reason reason_code = Reason::kNone;
  std::string reason;
  Line line;                                 // processing pixels, sky on the positive side
  std::vector<cv::Point2d> boundary;         // the kept sky-ground boundary (processing px)
  std::vector<cv::Point2d> inliers;          // boundary points the final line was fitted to
  std::vector<cv::Vec4f> segments;           // all LSD segments in the band
  std::vector<int> cluster, ransac_inliers;  // indices into `segments`
  double support = 0;                        // fraction of the boundary within 2 px of the line
  int second_part_points = 0;                // size of the boundary's second largest part (step 2)
};

// Which part of the boundary step 2 keeps. A sky band (a hazy or glowing strip between the
// ground and a darker upper sky) has two long parts, one on each side; only one is the horizon.
enum class BoundaryPart { kLargest, kSecond };

// Step 1's two sets without findContours: `filled` = the sky mask with its holes filled (255),
// `boundary` = 255 at the pixels of its outer contour that are not on the image border. For an
// 8-connected sky and 4-connected ground, identical to the points of findContours(RETR_EXTERNAL,
// CHAIN_APPROX_NONE) and drawContours(FILLED) (tests/test_line_extract.cpp checks it).
void outer_contour(const cv::Mat& sky_mask, cv::Mat& filled, cv::Mat& boundary, std::vector<int>& stack);

// `prior` (optional, processing pixels): the line predicted from the previous frames. Its angle
// supervises the cluster centre: each centre's score (step 5) is multiplied by
// 1 + prior_gain·exp(−½(ΔA/A_thr)²), ΔA = the centre's angle difference to the prior.
// Fills `out`; its vectors keep their capacity across calls.
void extract_horizon_line(const cv::Mat& sky_mask, const LineParams& params, LineWorkspace& ws, const Line* prior,
                          LineResult& out, BoundaryPart part = BoundaryPart::kLargest);
LineResult extract_horizon_line(const cv::Mat& sky_mask, const LineParams& params, LineWorkspace& ws,
                                const Line* prior = nullptr, BoundaryPart part = BoundaryPart::kLargest);

}  // namespace horizon::ghld
