// GHLD stage 1: graph-based image segmentation as modified in Section III-B of
// Xu et al., "Graph-Based Horizon Line Detection for UAV Navigation" (seed 000).
//
// The base algorithm is Felzenszwalb & Huttenlocher's greedy MST clustering [28]: vertices are
// pixels, edges join 8-neighbours, edges are visited in ascending weight and two components
// merge when the edge is not larger than either component's internal variation plus τ.
// The paper changes four things, all implemented here:
//   1. no pre-smoothing of the image (the gradient at the sky-ground edge is kept);
//   2. the weight of the edge between neighbours p and q = p + e is not |I(p) − I(q)| but the
//      intensity difference across a distance d_n along e. OUR READING: the two samples are the
//      ends of a run of d_n + 1 collinear pixels that contains p and q, centred on the edge:
//          w(p, q) = | I(p − h·e) − I(q + (d_n − 1 − h)·e) |,  h = ⌊(d_n − 1)/2⌋,
//      coordinates clamped to the image. d_n = 1 gives [28]'s |I(p) − I(q)|. A slow ramp of g
//      grey levels per pixel then weighs d_n·g, as the paper intends ("the accumulation of the
//      gradient along distance d_n"), while flat regions stay at ≈ 0;
//   3. the merge criterion (1): Dif < MInt (2) with τ(C) = k/|C| + b, AND the global terms
//      |MnI(Cm) − MnI(Cn)| < ThrI and |MnW(Cm) − MnW(Cn)| < ThrW. OUR READING of MnW(C): the
//      mean weight of the edges of C's minimum spanning tree (the edges that merged it; 0 for a
//      single pixel) — the component's typical internal texture, so a smooth sky does not swallow
//      a textured ground region of similar brightness. MnI(C) is the mean grey level of C.
//   4. post-processing: a component smaller than ThrS pixels is merged into the neighbour across
//      its lowest-weight edge (edges visited in ascending order, as in [28]'s reference code).
//
// Speed (issue 6 shape already): integer weights sorted by counting sort (linear time), each
// undirected edge once, a flat union-find with path halving and union by size, all buffers in a
// reusable workspace so a steady frame size allocates nothing.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace horizon::ghld {

struct SegmentParams {
  int d_n = 3;           // III-B modification 2: distance between the weighed samples (1 = [28])
  double k = 5.0;        // eq. (2): τ(C) = k/|C| + b
  double b = 3.5;        // eq. (2): constant part of τ
  double thr_w = 6.0;    // eq. (1): |MnW(Cn) − MnW(Cm)| < ThrW (grey levels)
  double thr_i = 50.0;   // eq. (1): |MnI(Cn) − MnI(Cm)| < ThrI (grey levels)
  int thr_s = 100;       // III-B modification 4: components below ThrS pixels are merged
  bool eight_connected = true;  // [28] uses the 8-neighbourhood

  void validate() const;  // throws horizon::Error
};

// Per-component running sums kept at the union-find roots.
struct SegmentWorkspace {
  std::vector<uint32_t> parent, size;
  std::vector<float> int_w;      // Int(C): largest MST edge weight (= last merged weight)
  std::vector<float> sum_w;      // sum of MST edge weights (MnW = sum_w / (size − 1))
  std::vector<float> sum_i;      // sum of grey levels (MnI = sum_i / size)
  std::vector<uint32_t> edge_a, edge_b;   // edges sorted by weight (counting sort)
  std::vector<uint8_t> edge_w_sorted;
  std::vector<uint32_t> count;   // counting-sort histogram
  std::vector<uint32_t> edge_a_raw, edge_b_raw;
  std::vector<uint8_t> edge_w_raw;
  std::vector<int32_t> root_to_label;
};

struct Segmentation {
  cv::Mat labels;      // CV_32S, component index in [0, count) per pixel
  int count = 0;
};

// Segment a CV_8U grey image. `ws` may be reused across frames.
Segmentation segment_graph(const cv::Mat& gray8, const SegmentParams& params, SegmentWorkspace& ws);
Segmentation segment_graph(const cv::Mat& gray8, const SegmentParams& params);

}  // namespace horizon::ghld
