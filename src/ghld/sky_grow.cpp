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

void grow_sky(const Segmentation& seg, const cv::Mat& gray8, const CascadeResult& cas, const SkyGrowParams& p,
              SkyGrowWorkspace& ws, cv::Mat& mask) {
  p.validate();
  const int n = seg.count, W = gray8.cols, H = gray8.rows;
  mask.create(H, W, CV_8U);
  ws.sky.assign(size_t(std::max(n, 0)), 0);
  uint8_t* sky = ws.sky.data();
  if (cas.found) sky[size_t(cas.sky.label)] = 1;
  auto write_mask = [&] {
    for (int y = 0; y < H; ++y) {
      const int32_t* L = seg.labels.ptr<int32_t>(y);
      uint8_t* M = mask.ptr<uint8_t>(y);
      for (int x = 0; x < W; ++x) M[x] = sky[size_t(L[x])] ? 255 : 0;
    }
  };
  if (!p.enabled || !cas.found) {
    write_mask();
    return;
  }

  // Texture per component and the label pairs across every pixel edge, in one pass.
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
        if (L[x + 1] == l) { tex_sum[l] += uint64_t(std::abs(int(G[x + 1]) - int(G[x]))); ++tex_n[l]; }
        else link(uint32_t(l), uint32_t(L[x + 1]));
      }
      if (Ld) {
        if (Ld[x] == l) { tex_sum[l] += uint64_t(std::abs(int(Gd[x]) - int(G[x]))); ++tex_n[l]; }
        else link(uint32_t(l), uint32_t(Ld[x]));
      }
    }
  }
  // Compressed adjacency, both directions (repeated neighbours are harmless to the search).
  ws.adj_start.assign(size_t(n) + 1, 0);
  uint32_t* start = ws.adj_start.data();
  const size_t n_pairs = ws.pairs.size() / 2;
  for (size_t i = 0; i < n_pairs; ++i) {
    ++start[ws.pairs[2 * i] + 1];
    ++start[ws.pairs[2 * i + 1] + 1];
  }
  for (int c = 0; c < n; ++c) start[c + 1] += start[c];
  ws.adj.resize(2 * n_pairs);
  {
    // Fill with a moving cursor per component (the start array shifted by one, restored after).
    for (int c = n; c > 0; --c) start[c] = start[c - 1];
    start[0] = 0;
    for (size_t i = 0; i < n_pairs; ++i) {
      const uint32_t a = ws.pairs[2 * i], b = ws.pairs[2 * i + 1];
      ws.adj[start[a + 1]++] = b;
      ws.adj[start[b + 1]++] = a;
    }
  }
  const double otsu = otsu_threshold(gray8) + p.otsu_margin;

  // Breadth or depth first does not matter: a component joins when it is adjacent to the grown
  // sky and sky-like itself, so the result is the connected set of sky-like components.
  ws.stack.clear();
  ws.stack.push_back(cas.sky.label);
  while (!ws.stack.empty()) {
    const int c = ws.stack.back();
    ws.stack.pop_back();
    for (uint32_t k = start[c]; k < start[c + 1]; ++k) {
      const uint32_t nb = ws.adj[k];
      if (sky[nb]) continue;
      const auto& st = cas.components[nb];
      const double tex = tex_n[nb] ? double(tex_sum[nb]) / double(tex_n[nb]) : 0.0;
      if (st.mean_intensity >= otsu && tex <= p.max_texture) {
        sky[nb] = 1;
        ws.stack.push_back(int(nb));
      }
    }
  }
  write_mask();
}

}  // namespace horizon::ghld
