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
// Implementation: integer weights sorted by counting sort (linear time; the two image halves
// scattered side by side), each undirected edge once, a flat union-find with path halving and
// union by size, the main loop stopped at the first weight no threshold can reach, all buffers
// in a reusable workspace so a steady frame size allocates nothing. The labels are exactly those
// of the straightforward algorithm (test SameLabelsAsTheStraightforwardAlgorithm).
#pragma once

#include "horizon/ghld.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace horizon::ghld {

// Buffers reused across frames: at a steady frame size a call allocates nothing.
struct SegmentWorkspace {
  // What criterion (1) reads at the two roots of every edge (16 bytes, one cache line access),
  // recomputed from the running sums at each merge (at most N − 1 times, against 4N edges).
  struct Node {
    float tau;      // Int(C) + τ(C) = Int(C) + k/|C| + b, eq. (2)
    float mean_i;   // MnI(C) = sum_i / |C|
    float mean_w;   // MnW(C) = sum_w / (|C| − 1), 0 for a single pixel
    uint32_t size;  // |C|
  };
  struct Sums {   // read only when two components merge
    float int_w;  // Int(C): largest MST edge weight (= last merged weight)
    float sum_w;  // sum of MST edge weights
    float sum_i;  // sum of grey levels
  };
  std::vector<uint32_t> parent;        // union-find forest over pixels
  std::vector<Node> node;              // valid at roots
  std::vector<Sums> sums;              // valid at roots
  std::vector<uint8_t> weight;         // per direction, per pixel: the edge's d_n-spaced weight
  std::vector<uint32_t> edges;         // sorted by weight: pixel index << 2 | direction
  std::vector<uint32_t> count;         // counting-sort bucket ends
  std::vector<uint32_t> rejected;      // edges across components that failed (1), in order
  std::vector<uint32_t> rejected_end;  // per weight: end of its run in `rejected`
  std::vector<int32_t> root_to_label;
  cv::Mat labels;  // CV_32S output buffer
};

struct Segmentation {
  cv::Mat labels;  // CV_32S, component index in [0, count) per pixel (the workspace's buffer)
  int count = 0;
};

// Segment a CV_8U grey image. `ws` may be reused across frames; the returned labels share its
// buffer, so they are overwritten by the next call with the same workspace (clone to keep them).
Segmentation segment_graph(const cv::Mat& gray8, const SegmentParams& params, SegmentWorkspace& ws);
Segmentation segment_graph(const cv::Mat& gray8, const SegmentParams& params);

}  // namespace horizon::ghld
