#include "image/active_area.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>

namespace horizon {

namespace {

inline int luminance(const uint8_t* p) { return (p[0] + 2 * p[1] + p[2] + 2) >> 2; }

// The median luminance of a line of n pixels (stride in bytes between them) and whether all but
// `outliers` of them lie within the tolerance of it.
bool constant_line(const uint8_t* first, int n, size_t stride, int tolerance, double outliers, int& colour) {
  int hist[256] = {};
  for (int i = 0; i < n; ++i) ++hist[luminance(first + size_t(i) * stride)];
  int acc = 0, median = 0;
  while (median < 255 && (acc += hist[median]) * 2 < n) ++median;
  int within = 0;
  for (int v = std::max(0, median - tolerance); v <= std::min(255, median + tolerance); ++v) within += hist[v];
  colour = median;
  return within >= n - int(outliers * n);
}

// Whether the first min_bar_px lines from one edge are strictly constant lines of one colour.
bool bar_edge(const cv::Mat& bgr8, bool rows, bool from_start, const ActiveAreaParams& p, int& colour) {
  const int count = rows ? bgr8.rows : bgr8.cols, n = rows ? bgr8.cols : bgr8.rows;
  const size_t stride = rows ? 3 : bgr8.step;
  for (int w = 0; w < std::min(p.min_bar_px, count); ++w) {
    const int line = from_start ? w : count - 1 - w;
    const uint8_t* first = rows ? bgr8.ptr<uint8_t>(line) : bgr8.ptr<uint8_t>(0) + size_t(line) * 3;
    int c = 0;
    if (!constant_line(first, n, stride, p.tolerance, p.outlier_fraction, c)) return false;
    if (w == 0)
      colour = c;
    else if (std::abs(c - colour) > p.tolerance)
      return false;
  }
  return true;
}

// The width of the bar along one edge (lines are rows or columns of `bgr8`, counted inward from
// the first or the last), 0 when there is none. A bar starts with min_bar_px strictly constant
// lines at the edge; inward, a line of its colour continues it even with glyphs drawn over it
// (up to glyph_fraction of its pixels), and the bar ends at the last such line, provided most
// lines up to it are bar lines. `colour` is the bar's.
int bar_width(const cv::Mat& bgr8, bool rows, bool from_start, const ActiveAreaParams& p, int& colour) {
  const int count = rows ? bgr8.rows : bgr8.cols, n = rows ? bgr8.cols : bgr8.rows;
  const size_t stride = rows ? 3 : bgr8.step;
  const int limit = std::min(count, int(p.max_bar_fraction * count));
  int last = -1, bar_lines = 0;
  for (int w = 0; w < limit; ++w) {
    const int line = from_start ? w : count - 1 - w;
    const uint8_t* first = rows ? bgr8.ptr<uint8_t>(line) : bgr8.ptr<uint8_t>(0) + size_t(line) * 3;
    const bool at_edge = w < p.min_bar_px;
    int c = 0;
    bool bar = constant_line(first, n, stride, p.tolerance, at_edge ? p.outlier_fraction : p.glyph_fraction, c);
    if (w == 0) colour = c;
    bar = bar && std::abs(c - colour) <= p.tolerance;
    if (at_edge && !bar) return 0;
    if (bar) {
      ++bar_lines;
      last = w;
    }
  }
  return last >= 0 && bar_lines >= 0.8 * (last + 1) ? last + 1 : 0;
}

// The pair of bars along one axis, or none: [lo, hi) is the active span of that axis.
void active_span(const cv::Mat& bgr8, bool rows, const ActiveAreaParams& p, int& lo, int& hi) {
  const int count = rows ? bgr8.rows : bgr8.cols;
  lo = 0;
  hi = count;
  // Both edges must start as bars of one colour before either is followed inward: a frame without
  // bars costs a few lines per edge.
  int c0 = 0, c1 = 0;
  if (!bar_edge(bgr8, rows, true, p, c0) || !bar_edge(bgr8, rows, false, p, c1) || std::abs(c0 - c1) > p.tolerance)
    return;
  const int a = bar_width(bgr8, rows, true, p, c0);
  if (a < p.min_bar_px) return;
  const int b = bar_width(bgr8, rows, false, p, c1);
  if (b < p.min_bar_px || std::abs(c0 - c1) > p.tolerance || a + b > p.max_bar_fraction * count) return;
  lo = a;
  hi = count - b;
}

// Line `line` of the axis (a row when `rows`) as a bar line of `colour`: constant but for glyphs.
bool bar_line(const cv::Mat& bgr8, bool rows, int line, int colour, const ActiveAreaParams& p) {
  const int n = rows ? bgr8.cols : bgr8.rows;
  const size_t stride = rows ? 3 : bgr8.step;
  const uint8_t* first = rows ? bgr8.ptr<uint8_t>(line) : bgr8.ptr<uint8_t>(0) + size_t(line) * 3;
  int c = 0;
  return constant_line(first, n, stride, p.tolerance, p.glyph_fraction, c) && std::abs(c - colour) <= p.tolerance;
}

// active_area_holds along one axis, for the span [lo, hi) of `count` lines.
bool span_holds(const cv::Mat& bgr8, bool rows, int lo, int hi, const ActiveAreaParams& p) {
  const int count = rows ? bgr8.rows : bgr8.cols;
  int c0 = 0, c1 = 0;
  const bool edges =
      bar_edge(bgr8, rows, true, p, c0) && bar_edge(bgr8, rows, false, p, c1) && std::abs(c0 - c1) <= p.tolerance;
  if (lo == 0 && hi == count) return !edges;
  if (!edges || lo < 1 || hi > count - 1 || hi <= lo) return false;
  return bar_line(bgr8, rows, lo - 1, c0, p) && bar_line(bgr8, rows, hi, c1, p) && !bar_line(bgr8, rows, lo, c0, p) &&
         !bar_line(bgr8, rows, hi - 1, c1, p);
}

}  // namespace

bool active_area_holds(const cv::Mat& bgr8, const cv::Rect& a, const ActiveAreaParams& p) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3 || (a & cv::Rect(0, 0, bgr8.cols, bgr8.rows)) != a) return false;
  return span_holds(bgr8, false, a.x, a.x + a.width, p) && span_holds(bgr8, true, a.y, a.y + a.height, p);
}

cv::Rect find_active_area(const cv::Mat& bgr8, const ActiveAreaParams& p) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3) return {0, 0, bgr8.cols, bgr8.rows};
  int x0, x1, y0, y1;
  active_span(bgr8, false, p, x0, x1);  // pillarbox: columns
  active_span(bgr8, true, p, y0, y1);   // letterbox: rows
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace horizon
