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

inline uint32_t find_root(uint32_t* parent, uint32_t x) {
  // Path halving: every other node on the path points to its grandparent.
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// Each undirected edge once, as (pixel p, direction): q = p + (dx, dy) with the four forward
// directions of the 8-neighbourhood (4-neighbourhood: the first two).
constexpr int kDx[4] = {1, 0, 1, 1};
constexpr int kDy[4] = {0, 1, 1, -1};

// The d_n-spaced weight of every edge of one direction that stays in the image, written at its
// pixel p in `wd` (row-major) and counted in `hist` (weights are in [0, 255]).
void edge_weights_of_direction(const cv::Mat& g, int d_n, int dir, int y_begin, int y_end, uint8_t* wd,
                               uint32_t* hist) {
  const int W = g.cols, H = g.rows;
  const int h = (d_n - 1) / 2;  // samples at p − h·e and q + (d_n − 1 − h)·e
  const int t = d_n - 1 - h;
  const int dx = kDx[dir], dy = kDy[dir];
  // Four interleaved histograms: consecutive equal weights (flat sky) do not wait on each other.
  uint32_t hist4[4][256] = {};
  for (int y = y_begin; y < y_end; ++y) {
    const int qy = y + dy;
    if (qy < 0 || qy >= H) continue;
    const uint8_t* r0 = g.ptr<uint8_t>(std::clamp(y - h * dy, 0, H - 1));
    const uint8_t* r1 = g.ptr<uint8_t>(std::clamp(qy + t * dy, 0, H - 1));
    uint8_t* out = wd + size_t(y) * size_t(W);
    const int n = W - dx;  // edges of this row
    if (dx == 0) {
      for (int x = 0; x < W; ++x) out[x] = uint8_t(std::abs(int(r0[x]) - int(r1[x])));
    } else {
      // Clamped samples near the two ends only; the interior loop has none (and vectorises).
      const int x_lo = std::min(h, n), x_hi = std::max(x_lo, W - 2 - t);
      for (int x = 0; x < x_lo; ++x)
        out[x] = uint8_t(std::abs(int(r0[std::max(x - h, 0)]) - int(r1[std::min(x + 1 + t, W - 1)])));
      const uint8_t* a = r0 - h;
      const uint8_t* c = r1 + 1 + t;
      for (int x = x_lo; x < x_hi; ++x) out[x] = uint8_t(std::abs(int(a[x]) - int(c[x])));
      for (int x = x_hi; x < n; ++x)
        out[x] = uint8_t(std::abs(int(r0[std::max(x - h, 0)]) - int(r1[std::min(x + 1 + t, W - 1)])));
    }
    int x = 0;
    for (; x + 4 <= n; x += 4) {
      ++hist4[0][out[x]];
      ++hist4[1][out[x + 1]];
      ++hist4[2][out[x + 2]];
      ++hist4[3][out[x + 3]];
    }
    for (; x < n; ++x) ++hist4[0][out[x]];
  }
  for (int w = 0; w < 256; ++w) hist[w] += hist4[0][w] + hist4[1][w] + hist4[2][w] + hist4[3][w];
}

// The union-find forest over the pixels. Each root carries the statistics of criterion (1) and,
// precomputed when it changes (at most N − 1 times, against 4N edge visits), the three
// quantities the criterion compares: MInt's half τ-term Int(C) + k/|C| + b (2), MnI(C) and MnW(C).
struct Forest {
  uint32_t* parent;
  SegmentWorkspace::Node* node;
  SegmentWorkspace::Sums* sums;
  const int64_t* q_offset;  // index offset from p to q per direction
  float k, b;

  // ra, rb roots; w = merging edge weight. Returns the merged component's root.
  uint32_t join(uint32_t ra, uint32_t rb, float w) const {
    if (node[ra].size < node[rb].size) std::swap(ra, rb);
    parent[rb] = ra;
    SegmentWorkspace::Node& A = node[ra];
    SegmentWorkspace::Sums& SA = sums[ra];
    const SegmentWorkspace::Sums& SB = sums[rb];
    A.size += node[rb].size;
    SA.int_w = std::max({SA.int_w, SB.int_w, w});
    SA.sum_w += SB.sum_w + w;
    SA.sum_i += SB.sum_i;
    A.tau = SA.int_w + k / float(A.size) + b;
    A.mean_i = SA.sum_i / float(A.size);
    A.mean_w = A.size > 1 ? SA.sum_w / float(A.size - 1) : 0.f;
    return ra;
  }
  // The roots of an edge's two pixels.
  void roots(uint32_t e, uint32_t& ra, uint32_t& rb) const {
    const uint32_t a = e >> 2;
    const uint32_t q = uint32_t(int64_t(a) + q_offset[e & 3u]);
    ra = find_root(parent, a);
    rb = find_root(parent, q);
  }
};

// Every pixel its own component.
Forest init_forest(const cv::Mat& gray8, const SegmentParams& p, SegmentWorkspace& ws, const int64_t* q_offset) {
  const int W = gray8.cols, H = gray8.rows;
  const uint32_t N = uint32_t(W) * uint32_t(H);
  ws.parent.resize(N);
  ws.node.resize(N);
  ws.sums.resize(N);
  const Forest f{ws.parent.data(), ws.node.data(), ws.sums.data(), q_offset, float(p.k), float(p.b)};
  for (int y = 0; y < H; ++y) {
    const uint8_t* r = gray8.ptr<uint8_t>(y);
    const uint32_t base = uint32_t(y) * uint32_t(W);
    for (int x = 0; x < W; ++x) {
      f.parent[base + x] = base + x;
      f.sums[base + x] = {0.f, 0.f, float(r[x])};
      f.node[base + x] = {0.f + f.k / 1.f + f.b, float(r[x]), 0.f, 1u};
    }
  }
  return f;
}

// The main loop over the sorted edges with criterion (1). Edges that join two components but
// fail it are kept, in order, for the post-processing (every other edge lies inside one
// component for good). No component's threshold Int(C) + k/|C| + b has ever exceeded max_tau,
// and only a merge can raise it: from the first weight at or above it no edge can pass line 1
// of (1), so no merge happens any more, and the loop stops there. Returns that weight (256 when
// it was never reached).
int merge_by_criterion(const SegmentParams& p, const Forest& f, SegmentWorkspace& ws, const uint32_t* count,
                       const uint32_t* edges, size_t n_edges) {
  ws.rejected.resize(n_edges);
  uint32_t* rejected = ws.rejected.data();
  uint32_t* rejected_end = ws.rejected_end.data();  // per weight
  uint32_t n_rejected = 0;
  const float thr_i = float(p.thr_i), thr_w = float(p.thr_w);
  float max_tau = f.k + f.b;
  for (int wi = 0; wi < 256; ++wi) {
    const float w = float(wi);  // Dif(Cm, Cn): edges come in ascending order
    if (w >= max_tau) return wi;
    for (uint32_t e = wi == 0 ? 0 : count[wi - 1], end = count[wi]; e < end; ++e) {
      uint32_t ra, rb;
      f.roots(edges[e], ra, rb);
      if (ra == rb) continue;
      const SegmentWorkspace::Node& A = f.node[ra];
      const SegmentWorkspace::Node& B = f.node[rb];
      if (w < std::min(A.tau, B.tau) &&              // eq. (1), line 1 with (2)
          std::fabs(A.mean_i - B.mean_i) < thr_i &&  // eq. (1), line 2
          std::fabs(A.mean_w - B.mean_w) < thr_w) {  // eq. (1), line 3
        max_tau = std::max(max_tau, f.node[f.join(ra, rb, w)].tau);
      } else {
        rejected[n_rejected++] = edges[e];
      }
    }
    rejected_end[wi] = n_rejected;
  }
  return 256;
}

// Post-processing (III-B modification 4): components smaller than ThrS merge across their
// lightest edge. Below first_unmergeable the edges are those the main loop rejected; from it
// on, all edges straight from the sorted list (the same result as visiting them twice).
void merge_small_components(const SegmentParams& p, const Forest& f, const SegmentWorkspace& ws, const uint32_t* count,
                            const uint32_t* edges, int first_unmergeable) {
  if (p.thr_s <= 1) return;
  const uint32_t thr_s = uint32_t(p.thr_s);
  const uint32_t* rejected = ws.rejected.data();
  const uint32_t* rejected_end = ws.rejected_end.data();
  for (int wi = 0; wi < 256; ++wi) {
    const float w = float(wi);
    const bool visited = wi < first_unmergeable;
    const uint32_t* list = visited ? rejected : edges;
    const uint32_t begin = visited ? (wi == 0 ? 0 : rejected_end[wi - 1]) : (wi == 0 ? 0 : count[wi - 1]);
    const uint32_t end = visited ? rejected_end[wi] : count[wi];
    for (uint32_t e = begin; e < end; ++e) {
      uint32_t ra, rb;
      f.roots(list[e], ra, rb);
      if (ra != rb && (f.node[ra].size < thr_s || f.node[rb].size < thr_s)) f.join(ra, rb, w);
    }
  }
}

// Compact labels, numbered in raster order of first appearance. Returns their number.
int32_t compact_labels(int W, int H, const Forest& f, SegmentWorkspace& ws) {
  const uint32_t N = uint32_t(W) * uint32_t(H);
  ws.labels.create(H, W, CV_32S);
  ws.root_to_label.resize(N);
  int32_t* root_to_label = ws.root_to_label.data();
  std::fill(root_to_label, root_to_label + N, -1);
  int32_t next = 0;
  for (int y = 0; y < H; ++y) {
    int32_t* L = ws.labels.ptr<int32_t>(y);
    const uint32_t base = uint32_t(y) * uint32_t(W);
    for (int x = 0; x < W; ++x) {
      const uint32_t r = find_root(f.parent, base + x);
      int32_t& lab = root_to_label[r];
      if (lab < 0) lab = next++;
      L[x] = lab;
    }
  }
  return next;
}

// Bucket starts from the two halves' histograms: count[w] becomes the top half's cursor (the
// start of bucket w) and cursor_bottom[w] where its bottom-half edges begin; count[256] = all.
void bucket_starts(uint32_t* count, const uint32_t* count_bottom, uint32_t* cursor_bottom) {
  uint32_t start = 0;
  for (int w = 0; w < 256; ++w) {
    const uint32_t n_top = count[w + 1], n_bottom = count_bottom[w + 1];
    count[w] = start;
    cursor_bottom[w] = start + n_top;
    start += n_top + n_bottom;
  }
  count[256] = start;
}

// Scatter the edges into their buckets row by row, the directions of a row in turn (the order
// of the straightforward loop), the top and the bottom half side by side.
void scatter_edges(int W, int H, int ndir, const SegmentWorkspace& ws, uint32_t* count, uint32_t* cursor_bottom,
                   uint32_t* edges) {
  const uint32_t N = uint32_t(W) * uint32_t(H);
  const int y_mid = H / 2;
  auto row_edges = [&](int y, int dir) {  // edges of direction dir leaving row y
    const int qy = y + kDy[dir];
    return qy < 0 || qy >= H ? 0 : W - kDx[dir];
  };
  const int n_bottom_rows = H - y_mid;  // ≥ y_mid
  for (int i = 0; i < n_bottom_rows; ++i) {
    const int yt = i, yb = y_mid + i;
    const bool has_top = i < y_mid;
    const uint32_t base_t = uint32_t(yt) * uint32_t(W), base_b = uint32_t(yb) * uint32_t(W);
    for (int dir = 0; dir < ndir; ++dir) {
      const uint8_t* wt = ws.weight.data() + size_t(dir) * N + base_t;
      const uint8_t* wb = ws.weight.data() + size_t(dir) * N + base_b;
      const int nt = has_top ? row_edges(yt, dir) : 0, nb = row_edges(yb, dir);
      const int both = std::min(nt, nb);
      int x = 0;
      for (; x < both; ++x) {
        edges[count[wt[x]]++] = ((base_t + uint32_t(x)) << 2) | uint32_t(dir);
        edges[cursor_bottom[wb[x]]++] = ((base_b + uint32_t(x)) << 2) | uint32_t(dir);
      }
      for (int xt = x; xt < nt; ++xt) edges[count[wt[xt]]++] = ((base_t + uint32_t(xt)) << 2) | uint32_t(dir);
      for (int xb = x; xb < nb; ++xb) edges[cursor_bottom[wb[xb]]++] = ((base_b + uint32_t(xb)) << 2) | uint32_t(dir);
    }
  }
}

// Counting sort of the edges by weight (weights are integers in [0, 255]). The edges are
// generated direction by direction, row-major within a direction, and the sort is stable, so the
// visiting order (and the result) depends on nothing but the image. An edge is one 32-bit word:
// pixel index << 2 | direction; the weight is implied by its bucket. The scatter runs the top
// and the bottom half of the image side by side: two independent chains of bucket-cursor
// increments instead of one (flat sky repeats a weight, and each increment would otherwise wait
// for the previous one), so each half has its own histogram; within a bucket the top half's
// edges still precede the bottom half's. Afterwards bucket w spans [count[w−1], count[w]).
size_t sort_edges(const cv::Mat& gray8, const SegmentParams& p, SegmentWorkspace& ws) {
  const int W = gray8.cols, H = gray8.rows;
  const uint32_t N = uint32_t(W) * uint32_t(H);
  const int ndir = p.eight_connected ? 4 : 2;
  const int y_mid = H / 2;
  ws.count.assign(2 * 257, 0);
  ws.rejected_end.resize(256);
  uint32_t* count = ws.count.data();     // all edges: count[w] = end of bucket w − 1 ...
  uint32_t* count_bottom = count + 257;  // the bottom half's share of each bucket
  ws.weight.resize(size_t(N) * ndir);
  for (int dir = 0; dir < ndir; ++dir) {
    uint8_t* wd = ws.weight.data() + size_t(dir) * N;
    edge_weights_of_direction(gray8, p.d_n, dir, 0, y_mid, wd, count + 1);
    edge_weights_of_direction(gray8, p.d_n, dir, y_mid, H, wd, count_bottom + 1);
  }
  uint32_t cursor_bottom[256];
  bucket_starts(count, count_bottom, cursor_bottom);
  const size_t n_edges = count[256];
  ws.edges.resize(n_edges);
  scatter_edges(W, H, ndir, ws, count, cursor_bottom, ws.edges.data());
  // The top half's cursors now stop where the bottom half's edges begin; the bottom half's
  // cursors at the bucket ends.
  for (int w = 0; w < 256; ++w) count[w] = cursor_bottom[w];
  return n_edges;
}

}  // namespace

// The driver, as in [28]'s reference code: edge weights and sorting → criterion (1) → small
// components → labels.
Segmentation segment_graph(const cv::Mat& gray8, const SegmentParams& p, SegmentWorkspace& ws) {
  if (gray8.empty() || gray8.type() != CV_8UC1) {
    throw Error("segment_graph: expected a non-empty 8-bit single-channel image");
  }
  const int W = gray8.cols, H = gray8.rows;
  if (uint64_t(W) * uint64_t(H) >= (1u << 30)) throw Error("segment_graph: image too large (at most 2^30 pixels)");
  const int64_t q_offset[4] = {1, W, int64_t(W) + 1, 1 - int64_t(W)};
  const size_t n_edges = sort_edges(gray8, p, ws);
  const Forest f = init_forest(gray8, p, ws, q_offset);
  const int first_unmergeable = merge_by_criterion(p, f, ws, ws.count.data(), ws.edges.data(), n_edges);
  merge_small_components(p, f, ws, ws.count.data(), ws.edges.data(), first_unmergeable);
  Segmentation out;
  out.count = compact_labels(W, H, f, ws);
  out.labels = ws.labels;  // shares the workspace's buffer: valid until the next call with ws
  return out;
}

Segmentation segment_graph(const cv::Mat& gray8, const SegmentParams& params) {
  SegmentWorkspace ws;
  return segment_graph(gray8, params, ws);
}

}  // namespace horizon::ghld
