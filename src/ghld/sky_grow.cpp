#include "ghld/sky_grow.hpp"

#include "horizon/types.hpp"
#include "image/processing.hpp"

#include <algorithm>
#include <cmath>

namespace horizon::ghld {

void SkyGrowParams::validate() const {
  if (!(max_texture >= 0)) throw Error("GHLD sky growing: max_texture must be >= 0");
  if (!std::isfinite(otsu_margin)) throw Error("GHLD sky growing: otsu_margin must be finite");
}

namespace {

void write_mask(const Segmentation& seg, const uint8_t* sky, cv::Mat& mask) {
  for (int y = 0; y < mask.rows; ++y) {
    const int32_t* L = seg.labels.ptr<int32_t>(y);
    uint8_t* M = mask.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) M[x] = sky[size_t(L[x])] ? 255 : 0;
  }
}

// Texture per component (without kTexture, none) and the label pairs across every pixel edge,
// in one pass.
template <bool kTexture = true>
void texture_and_pairs(const Segmentation& seg, const cv::Mat& gray8, SkyGrowWorkspace& ws) {
  const int n = seg.count, W = gray8.cols, H = gray8.rows;
  ws.tex_sum.assign(size_t(n), 0);
  ws.tex_n.assign(size_t(n), 0);
  ws.pairs.clear();
  uint64_t* tex_sum = ws.tex_sum.data();
  uint64_t* tex_n = ws.tex_n.data();
  auto link = [&](uint32_t a, uint32_t b) {
    // Runs along a boundary repeat the same pair: skip the immediate repeat.
    const size_t m = ws.pairs.size();
    if (m >= 2 && ws.pairs[m - 2] == a && ws.pairs[m - 1] == b) return;
    ws.pairs.push_back(a);
    ws.pairs.push_back(b);
  };
  for (int y = 0; y < H; ++y) {
    const int32_t* L = seg.labels.ptr<int32_t>(y);
    const int32_t* Ld = y + 1 < H ? seg.labels.ptr<int32_t>(y + 1) : nullptr;
    const uint8_t* G = gray8.ptr<uint8_t>(y);
    const uint8_t* Gd = y + 1 < H ? gray8.ptr<uint8_t>(y + 1) : nullptr;
    for (int x = 0; x < W; ++x) {
      const int l = L[x];
      if (x + 1 < W) {
        if (L[x + 1] != l)
          link(uint32_t(l), uint32_t(L[x + 1]));
        else if constexpr (kTexture) {
          tex_sum[l] += uint64_t(std::abs(int(G[x + 1]) - int(G[x])));
          ++tex_n[l];
        }
      }
      if (Ld) {
        if (Ld[x] != l)
          link(uint32_t(l), uint32_t(Ld[x]));
        else if constexpr (kTexture) {
          tex_sum[l] += uint64_t(std::abs(int(Gd[x]) - int(G[x])));
          ++tex_n[l];
        }
      }
    }
  }
}

// Compressed adjacency of the `n` components, both directions (repeated neighbours are harmless
// to the search).
void build_adjacency(int n, SkyGrowWorkspace& ws) {
  ws.adj_start.assign(size_t(n) + 1, 0);
  uint32_t* start = ws.adj_start.data();
  const size_t n_pairs = ws.pairs.size() / 2;
  for (size_t i = 0; i < n_pairs; ++i) {
    ++start[ws.pairs[2 * i] + 1];
    ++start[ws.pairs[2 * i + 1] + 1];
  }
  for (int c = 0; c < n; ++c) start[c + 1] += start[c];
  ws.adj.resize(2 * n_pairs);
  // Fill with a moving cursor per component (the start array shifted by one, restored after).
  for (int c = n; c > 0; --c) start[c] = start[c - 1];
  start[0] = 0;
  for (size_t i = 0; i < n_pairs; ++i) {
    const uint32_t a = ws.pairs[2 * i], b = ws.pairs[2 * i + 1];
    ws.adj[start[a + 1]++] = b;
    ws.adj[start[b + 1]++] = a;
  }
}

// From the chosen component, every adjacent component at least as bright as `otsu` and at most
// max_texture textured joins. Breadth or depth first does not matter: the result is the
// connected set of sky-like components.
void absorb_neighbours(const CascadeResult& cas, const SkyGrowParams& p, double otsu, SkyGrowWorkspace& ws) {
  const uint32_t* start = ws.adj_start.data();
  uint8_t* sky = ws.sky.data();
  ws.stack.clear();
  ws.stack.push_back(cas.sky.label);
  while (!ws.stack.empty()) {
    const int c = ws.stack.back();
    ws.stack.pop_back();
    for (uint32_t k = start[c]; k < start[c + 1]; ++k) {
      const uint32_t nb = ws.adj[k];
      if (sky[nb]) continue;
      const auto& st = cas.components[nb];
      const double tex = ws.tex_n[nb] ? double(ws.tex_sum[nb]) / double(ws.tex_n[nb]) : 0.0;
      if (st.mean_intensity >= otsu && tex <= p.max_texture) {
        sky[nb] = 1;
        ws.stack.push_back(int(nb));
      }
    }
  }
}

// From the chosen component, every component reached without crossing `ground`.
void reach_around(int from, uint32_t ground, SkyGrowWorkspace& ws) {
  const uint32_t* start = ws.adj_start.data();
  uint8_t* sky = ws.sky.data();
  ws.stack.clear();
  ws.stack.push_back(from);
  while (!ws.stack.empty()) {
    const int c = ws.stack.back();
    ws.stack.pop_back();
    for (uint32_t k = start[c]; k < start[c + 1]; ++k) {
      const uint32_t nb = ws.adj[k];
      if (sky[nb] || nb == ground) continue;
      sky[nb] = 1;
      ws.stack.push_back(int(nb));
    }
  }
}

void split_sky_ground(const CascadeResult& cas, int ground, SkyGrowWorkspace& ws) {
  const uint32_t* start = ws.adj_start.data();
  uint8_t* side = ws.sky.data();
  ws.heap.clear();
  const auto push_neighbours = [&](int c) {
    for (uint32_t k = start[c]; k < start[c + 1]; ++k) {
      const int nb = int(ws.adj[k]);
      if (side[nb]) continue;
      const double step =
          std::fabs(cas.components[size_t(nb)].mean_intensity - cas.components[size_t(c)].mean_intensity);
      ws.heap.push_back({step, nb, side[c]});
      std::push_heap(ws.heap.begin(), ws.heap.end());
    }
  };
  side[ground] = 2;
  push_neighbours(cas.sky.label);
  push_neighbours(ground);
  while (!ws.heap.empty()) {
    std::pop_heap(ws.heap.begin(), ws.heap.end());
    const auto f = ws.heap.back();
    ws.heap.pop_back();
    if (side[f.component]) continue;
    side[f.component] = f.side;
    push_neighbours(f.component);
  }
  for (size_t c = 0; c < ws.sky.size(); ++c) side[c] = side[c] == 1;
}

// The sky's side of the component graph from `side_of` (given the graph, the sky's component and
// the ground's label), written as the mask.
template <typename SideOf>
void mask_from_graph(const Segmentation& seg, const cv::Mat& gray8, const CascadeResult& cas, SkyGrowWorkspace& ws,
                     cv::Mat& mask, SideOf side_of) {
  mask.create(gray8.rows, gray8.cols, CV_8U);
  ws.sky.assign(size_t(std::max(seg.count, 0)), 0);
  if (cas.found) {
    ws.sky[size_t(cas.sky.label)] = 1;
    texture_and_pairs<false>(seg, gray8, ws);
    build_adjacency(seg.count, ws);
    side_of();
  }
  write_mask(seg, ws.sky.data(), mask);
}

}  // namespace

void split_sky_from_ground(const Segmentation& seg, const cv::Mat& gray8, const CascadeResult& cas, int ground_label,
                           SkyGrowWorkspace& ws, cv::Mat& mask) {
  mask_from_graph(seg, gray8, cas, ws, mask, [&] { split_sky_ground(cas, ground_label, ws); });
}

void sky_short_of_ground(const Segmentation& seg, const cv::Mat& gray8, const CascadeResult& cas, int ground_label,
                         SkyGrowWorkspace& ws, cv::Mat& mask) {
  mask_from_graph(seg, gray8, cas, ws, mask, [&] { reach_around(cas.sky.label, uint32_t(ground_label), ws); });
}

void grow_sky(const Segmentation& seg, const cv::Mat& gray8, const CascadeResult& cas, const SkyGrowParams& p,
              SkyGrowWorkspace& ws, cv::Mat& mask) {
  mask.create(gray8.rows, gray8.cols, CV_8U);
  ws.sky.assign(size_t(std::max(seg.count, 0)), 0);
  if (cas.found) ws.sky[size_t(cas.sky.label)] = 1;
  if (p.enabled && cas.found) {
    texture_and_pairs(seg, gray8, ws);
    build_adjacency(seg.count, ws);
    absorb_neighbours(cas, p, otsu_threshold(gray8) + p.otsu_margin, ws);
  }
  write_mask(seg, ws.sky.data(), mask);
}

}  // namespace horizon::ghld
