#include "image/glyphs.hpp"

#include "horizon/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace horizon {

namespace {

struct Min {
  static constexpr uint8_t kNeutral = 255;
  static uint8_t of(uint8_t a, uint8_t b) { return std::min(a, b); }
};
struct Max {
  static constexpr uint8_t kNeutral = 0;
  static uint8_t of(uint8_t a, uint8_t b) { return std::max(a, b); }
};

// v[i] = Op over v[i … i + w − 1] for i in [0, n − w], in place: spans doubled (1, 2, 4, …)
// while they fit in w, then two overlapping spans. `v` holds n values; O(log w) passes.
template <typename Op>
void window_in_place(uint8_t* v, int n, int w) {
  int span = 1;
  for (; 2 * span <= w; span *= 2)
    for (int i = 0; i + span < n; ++i) v[i] = Op::of(v[i], v[i + span]);
  if (span < w)
    for (int i = 0; i + w - span < n; ++i) v[i] = Op::of(v[i], v[i + w - span]);
}

// The same over rows: row y of `rows` becomes Op over rows y … y + w − 1.
template <typename Op>
void window_rows_in_place(cv::Mat& rows, int w) {
  const int W = rows.cols;
  const auto step = [&](int offset) {
    for (int y = 0; y + offset < rows.rows; ++y) {
      uint8_t* d = rows.ptr<uint8_t>(y);
      const uint8_t* s = rows.ptr<uint8_t>(y + offset);
      for (int x = 0; x < W; ++x) d[x] = Op::of(d[x], s[x]);
    }
  };
  int span = 1;
  for (; 2 * span <= w; span *= 2) step(span);
  if (span < w) step(w - span);
}

// The square filter: rows padded by r on each side with Op's neutral value (the window cut at
// the edges), then columns the same way in `padded`.
template <typename Op>
void square_filter(const cv::Mat& src, int window, MorphScratch& scratch, cv::Mat& dst) {
  if (src.empty() || src.type() != CV_8UC1) throw Error("glyph filter: expected a non-empty 8-bit grey image");
  if (window < 1 || window % 2 == 0) throw Error("glyph filter: the window must be odd and positive");
  const int r = window / 2, W = src.cols, H = src.rows;
  // Kept at the largest window's height, so that windows of several sizes allocate nothing.
  if (scratch.padded.type() != CV_8UC1 || scratch.padded.cols != W || scratch.padded.rows < H + 2 * r)
    scratch.padded.create(H + 2 * r, W, CV_8UC1);
  cv::Mat padded = scratch.padded.rowRange(0, H + 2 * r);
  if (scratch.line.size() < size_t(W + 2 * r)) scratch.line.resize(size_t(W + 2 * r));
  uint8_t* line = scratch.line.data();
  for (int y = 0; y < H; ++y) {  // the pass overwrites the border: it is laid anew for each row
    std::fill(line, line + r, Op::kNeutral);
    std::fill(line + r + W, line + 2 * r + W, Op::kNeutral);
    std::copy_n(src.ptr<uint8_t>(y), W, line + r);
    window_in_place<Op>(line, W + 2 * r, window);
    std::copy_n(line, W, padded.ptr<uint8_t>(y + r));
  }
  for (int y = 0; y < r; ++y) {
    std::fill_n(padded.ptr<uint8_t>(y), W, Op::kNeutral);
    std::fill_n(padded.ptr<uint8_t>(H + r + y), W, Op::kNeutral);
  }
  window_rows_in_place<Op>(padded, window);
  dst.create(src.size(), CV_8UC1);
  padded.rowRange(0, H).copyTo(dst);
}

}  // namespace

void erode_u8(const cv::Mat& src, int window, MorphScratch& scratch, cv::Mat& dst) {
  square_filter<Min>(src, window, scratch, dst);
}
void dilate_u8(const cv::Mat& src, int window, MorphScratch& scratch, cv::Mat& dst) {
  square_filter<Max>(src, window, scratch, dst);
}

int glyph_window_px(double fraction, cv::Size size) {
  const double w = fraction * std::max(size.width, size.height);
  return std::max(3, 2 * int(std::lround(0.5 * (w - 1))) + 1);
}

int find_glyphs(const cv::Mat& gray8, int window, int min_contrast, GlyphWorkspace& ws) {
  if (window < 3 || window % 2 == 0) throw Error("glyph filter: the window must be odd and at least 3 px");
  // The brightest region near each pixel (the opening, dilated over three windows), and the
  // darkest (the closing, eroded over three windows).
  erode_u8(gray8, window, ws.pass, ws.strokes);
  dilate_u8(ws.strokes, 3 * window, ws.pass, ws.opened);
  dilate_u8(gray8, window, ws.pass, ws.strokes);
  erode_u8(ws.strokes, 3 * window, ws.pass, ws.closed);
  const int W = gray8.cols;
  const auto c = uint8_t(std::min(min_contrast, 255));
  int strokes = 0;
  for (int y = 0; y < gray8.rows; ++y) {
    const uint8_t* g = gray8.ptr<uint8_t>(y);
    const uint8_t* hi = ws.opened.ptr<uint8_t>(y);
    const uint8_t* lo = ws.closed.ptr<uint8_t>(y);
    uint8_t* m = ws.strokes.ptr<uint8_t>(y);
    for (int x = 0; x < W; ++x) {  // saturating differences, so that it vectorises
      const auto up = uint8_t(g[x] > hi[x] ? g[x] - hi[x] : 0);
      const auto down = uint8_t(lo[x] > g[x] ? lo[x] - g[x] : 0);
      m[x] = std::max(up, down) >= c ? 255 : 0;
    }
    for (int x = 0; x < W; ++x) strokes += m[x] >> 7;
  }
  dilate_u8(ws.strokes, 3, ws.pass, ws.mask);
  return strokes;
}

void fill_glyphs(const cv::Mat& gray8, int window, GlyphWorkspace& ws, cv::Mat& out) {
  if (out.data == gray8.data) throw Error("glyph filter: the output must not be the input");
  if (ws.mask.size() != gray8.size()) throw Error("glyph filter: the mask is not the image's size");
  gray8.copyTo(out);
  const int r = window, W = gray8.cols, H = gray8.rows;  // r reaches past a stroke and its outline
  ws.column_sum.resize(size_t(W));
  ws.column_count.resize(size_t(W));
  uint16_t* S = ws.column_sum.data();
  uint16_t* N = ws.column_count.data();
  for (int y = 0; y < H; ++y) {
    const uint8_t* m = ws.mask.ptr<uint8_t>(y);
    if (!std::memchr(m, 255, size_t(W))) continue;
    // The unmasked pixels' sum and count down each column of the rows y − r … y + r.
    std::fill_n(S, W, uint16_t(0));
    std::fill_n(N, W, uint16_t(0));
    for (int v = std::max(0, y - r); v <= std::min(H - 1, y + r); ++v) {
      const uint8_t* gv = gray8.ptr<uint8_t>(v);
      const uint8_t* mv = ws.mask.ptr<uint8_t>(v);
      for (int x = 0; x < W; ++x) {  // the mask is 0 or 255
        S[x] = uint16_t(S[x] + (gv[x] & ~mv[x]));
        N[x] = uint16_t(N[x] + 1 - (mv[x] >> 7));
      }
    }
    uint8_t* o = out.ptr<uint8_t>(y);
    for (const uint8_t* p = m; (p = static_cast<const uint8_t*>(std::memchr(p, 255, size_t(m + W - p)))); ++p) {
      const int x = int(p - m);
      int sum = 0, n = 0;
      for (int u = std::max(0, x - r); u <= std::min(W - 1, x + r); ++u) sum += S[u], n += N[u];
      if (n) o[x] = uint8_t((sum + n / 2) / n);
    }
  }
}

}  // namespace horizon
