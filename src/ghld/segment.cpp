#include "ghld/segment.hpp"

#include "horizon/types.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace horizon::ghld {

void SegmentParams::validate() const {
  auto fail = [](const std::string& m) { throw Error("GHLD segmentation parameters: " + m); };
  if (d_n < 1 || d_n > 32) fail("d_n = " + std::to_string(d_n) + " must be in [1, 32]");
  if (!(k >= 0) || !std::isfinite(k)) fail("k must be finite and >= 0");
  if (!(b >= 0) || !std::isfinite(b)) fail("b must be finite and >= 0");
  if (!(thr_w > 0)) fail("ThrW must be > 0");
  if (!(thr_i > 0)) fail("ThrI must be > 0");
  if (thr_s < 0) fail("ThrS must be >= 0");
}

namespace {

inline uint32_t find_root(std::vector<uint32_t>& parent, uint32_t x) {
  // Path halving: every other node on the path points to its grandparent.
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// Visit each undirected edge once with its d_n-spaced weight. f(a, b, w).
template <class F>
void for_each_edge(const cv::Mat& g, int d_n, bool eight, F&& f) {
  const int W = g.cols, H = g.rows;
  const int h = (d_n - 1) / 2;        // samples at p − h·e and q + (d_n − 1 − h)·e
  const int t = d_n - 1 - h;
  const int ndir = eight ? 4 : 2;
  static const int DX[4] = {1, 0, 1, 1};
  static const int DY[4] = {0, 1, 1, -1};
  for (int y = 0; y < H; ++y) {
    for (int dir = 0; dir < ndir; ++dir) {
      const int dx = DX[dir], dy = DY[dir];
      const int qy = y + dy;
      if (qy < 0 || qy >= H) continue;
      const int sy0 = std::clamp(y - h * dy, 0, H - 1);
      const int sy1 = std::clamp(qy + t * dy, 0, H - 1);
      const uint8_t* r0 = g.ptr<uint8_t>(sy0);
      const uint8_t* r1 = g.ptr<uint8_t>(sy1);
      const int xmax = W - dx;  // q.x = x + dx < W
      const uint32_t base_p = uint32_t(y) * W, base_q = uint32_t(qy) * W;
      if (dx == 0) {
        for (int x = 0; x < W; ++x) {
          f(base_p + x, base_q + x, uint8_t(std::abs(int(r0[x]) - int(r1[x]))));
        }
      } else {
        // Interior run where neither sample needs clamping in x, edges handled with clamps.
        for (int x = 0; x < xmax; ++x) {
          const int sx0 = std::max(x - h, 0);
          const int sx1 = std::min(x + 1 + t, W - 1);
          f(base_p + x, base_q + x + 1, uint8_t(std::abs(int(r0[sx0]) - int(r1[sx1]))));
        }
      }
    }
  }
}

}  // namespace

Segmentation segment_graph(const cv::Mat& gray8, const SegmentParams& p, SegmentWorkspace& ws) {
  if (gray8.empty() || gray8.type() != CV_8UC1) {
    throw Error("segment_graph: expected a non-empty 8-bit single-channel image");
  }
  p.validate();
  const int W = gray8.cols, H = gray8.rows;
  const uint32_t N = uint32_t(W) * uint32_t(H);

  // --- Counting sort of the edges by weight (weights are integers in [0, 255]).
  ws.count.assign(257, 0);
  size_t n_edges = 0;
  for_each_edge(gray8, p.d_n, p.eight_connected, [&](uint32_t, uint32_t, uint8_t w) {
    ++ws.count[size_t(w) + 1];
    ++n_edges;
  });
  for (int i = 1; i < 257; ++i) ws.count[i] += ws.count[i - 1];
  ws.edge_a.resize(n_edges);
  ws.edge_b.resize(n_edges);
  ws.edge_w_sorted.resize(n_edges);
  for_each_edge(gray8, p.d_n, p.eight_connected, [&](uint32_t a, uint32_t b, uint8_t w) {
    const uint32_t at = ws.count[w]++;
    ws.edge_a[at] = a;
    ws.edge_b[at] = b;
    ws.edge_w_sorted[at] = w;
  });

  // --- Union-find with the statistics of criterion (1).
  ws.parent.resize(N);
  ws.size.assign(N, 1);
  ws.int_w.assign(N, 0.f);
  ws.sum_w.assign(N, 0.f);
  ws.sum_i.resize(N);
  for (uint32_t i = 0; i < N; ++i) ws.parent[i] = i;
  for (int y = 0; y < H; ++y) {
    const uint8_t* r = gray8.ptr<uint8_t>(y);
    float* si = ws.sum_i.data() + size_t(y) * W;
    for (int x = 0; x < W; ++x) si[x] = r[x];
  }

  auto join = [&](uint32_t a, uint32_t b, float w) {  // a, b roots; w = merging edge weight
    if (ws.size[a] < ws.size[b]) std::swap(a, b);
    ws.parent[b] = a;
    ws.size[a] += ws.size[b];
    ws.int_w[a] = std::max({ws.int_w[a], ws.int_w[b], w});
    ws.sum_w[a] += ws.sum_w[b] + w;
    ws.sum_i[a] += ws.sum_i[b];
  };
  auto mean_w = [&](uint32_t r) { return ws.size[r] > 1 ? ws.sum_w[r] / float(ws.size[r] - 1) : 0.f; };
  auto mean_i = [&](uint32_t r) { return ws.sum_i[r] / float(ws.size[r]); };

  const float k = float(p.k), b = float(p.b), thr_i = float(p.thr_i), thr_w = float(p.thr_w);
  for (size_t e = 0; e < n_edges; ++e) {
    uint32_t ra = find_root(ws.parent, ws.edge_a[e]);
    uint32_t rb = find_root(ws.parent, ws.edge_b[e]);
    if (ra == rb) continue;
    const float w = ws.edge_w_sorted[e];  // Dif(Cm, Cn): edges come in ascending order
    const float mint = std::min(ws.int_w[ra] + k / float(ws.size[ra]) + b,
                                ws.int_w[rb] + k / float(ws.size[rb]) + b);  // eq. (2)
    if (!(w < mint)) continue;                                               // eq. (1), line 1
    if (!(std::fabs(mean_i(ra) - mean_i(rb)) < thr_i)) continue;             // eq. (1), line 2
    if (!(std::fabs(mean_w(ra) - mean_w(rb)) < thr_w)) continue;             // eq. (1), line 3
    join(ra, rb, w);
  }

  // --- Post-processing: merge components smaller than ThrS across their lightest edge.
  if (p.thr_s > 1) {
    const uint32_t thr_s = uint32_t(p.thr_s);
    for (size_t e = 0; e < n_edges; ++e) {
      uint32_t ra = find_root(ws.parent, ws.edge_a[e]);
      uint32_t rb = find_root(ws.parent, ws.edge_b[e]);
      if (ra != rb && (ws.size[ra] < thr_s || ws.size[rb] < thr_s)) join(ra, rb, ws.edge_w_sorted[e]);
    }
  }

  // --- Compact labels.
  Segmentation out;
  out.labels.create(H, W, CV_32S);
  ws.root_to_label.assign(N, -1);
  int next = 0;
  for (int y = 0; y < H; ++y) {
    int32_t* L = out.labels.ptr<int32_t>(y);
    for (int x = 0; x < W; ++x) {
      const uint32_t r = find_root(ws.parent, uint32_t(y) * W + x);
      int32_t& lab = ws.root_to_label[r];
      if (lab < 0) lab = next++;
      L[x] = lab;
    }
  }
  out.count = next;
  return out;
}

Segmentation segment_graph(const cv::Mat& gray8, const SegmentParams& params) {
  SegmentWorkspace ws;
  return segment_graph(gray8, params, ws);
}

}  // namespace horizon::ghld
