// Beyond the paper: grow the sky component over its sky-like neighbours.
//
// The modified segmentation often splits a cloudy sky into several components (clouds, blue
// sky, a hazy band at the horizon). The cascade (III-C) keeps one of them, and its boundary with
// the next sky component then looks like a horizon. Here the chosen component absorbs, breadth
// first, every adjacent component whose mean grey level is at least the Otsu threshold of the
// frame (the global sky/ground split) and whose texture (mean absolute grey-level difference
// between 4-neighbours) is at most `max_texture` — sky is bright and smooth, ground is darker or
// textured. The paper preset does not grow (max_rounds = 0).
#pragma once

#include "horizon/ghld.hpp"

#include "ghld/cascade.hpp"
#include "ghld/segment.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace horizon::ghld {

// Per-component texture sums and the component adjacency (compressed rows), reused across frames.
struct SkyGrowWorkspace {
  std::vector<uint64_t> tex_sum, tex_n;
  std::vector<uint32_t> pairs;      // (a, b) label pairs across a pixel edge, flattened
  std::vector<uint32_t> adj_start;  // adjacency of component c: adj[adj_start[c] .. adj_start[c+1])
  std::vector<uint32_t> adj;
  std::vector<uint8_t> sky;
  std::vector<int> stack;
  struct Frontier {  // split_sky_from_ground's heap entries
    double step;     // |mean grey level − its labelled neighbour's|
    int component;
    uint8_t side;                                                      // 1 sky, 2 ground
    bool operator<(const Frontier& o) const { return step > o.step; }  // a min-heap by step
  };
  std::vector<Frontier> heap;
};

// Writes the sky mask (CV_8U, 255 = sky) of the chosen component and the components it absorbed
// into `mask` (its buffer is reused at a steady size).
void grow_sky(const Segmentation& seg, const cv::Mat& gray8, const CascadeResult& cascade, const SkyGrowParams& params,
              SkyGrowWorkspace& ws, cv::Mat& mask);

// A cold sky over warm ground (the sky darker, GhldParams::sky_polarity): the sky brightens
// toward the horizon as its path through the air lengthens, so its darkest component stops short
// of the horizon, and the sky is what the warm ground (component `ground_label`) is not. Only
// what is connected to the sky's component counts, through any components but the ground's:
// fields and roads beyond the warm ground, cut off from the sky by it, are not sky. Writes the
// mask (CV_8U, 255 = sky) into `mask`, its buffer reused at a steady size.
void sky_short_of_ground(const Segmentation& seg, const cv::Mat& gray8, const CascadeResult& cascade, int ground_label,
                         SkyGrowWorkspace& ws, cv::Mat& mask);
// Under an even cold sky (an overcast deck, GhldParams::even_sky_ramp) the sky is nearly as warm
// as the far ground, and the ground's pieces along the horizon that are not the warm ground's
// component touch the sky. Seeded region growing on the component graph (Adams and Bischof,
// over components): from the sky's component and the ground's, the unlabelled component with
// the least step in mean grey level to a labelled neighbour takes that neighbour's side, until
// every component reached is labelled. Writes the sky's side as the mask, as above.
void split_sky_from_ground(const Segmentation& seg, const cv::Mat& gray8, const CascadeResult& cascade,
                           int ground_label, SkyGrowWorkspace& ws, cv::Mat& mask);

}  // namespace horizon::ghld
