#include "ghld/line_extract.hpp"
#include "horizon/angles.hpp"

#include "geometry/line_fit.hpp"
#include "image/processing.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace horizon::ghld {

void LineParams::validate() const {
  auto fail = [](const std::string& m) { throw Error("GHLD line extraction parameters: " + m); };
  lsd.validate();
  if (!(band_px > 0)) fail("band_px must be > 0");
  if (!(a_thr_deg > 0 && a_thr_deg <= 90)) fail("a_thr_deg must be in (0, 90]");
  if (!(ransac_threshold_px > 0)) fail("ransac_threshold_px must be > 0");
  if (ransac_max_hypotheses < 1) fail("ransac_max_hypotheses must be >= 1");
  if (refine_iterations < 0) fail("refine_iterations must be >= 0");
  if (!(refine_band_px > 0) || !(refine_min_band_px > 0)) fail("refine bands must be > 0");
  if (!(second_part_fraction >= 0 && second_part_fraction <= 1)) fail("second_part_fraction must be in [0, 1]");
}

namespace {

// Orientation of a segment folded into (−90°, 90°].
double segment_angle_deg(const cv::Vec4f& s) {
  return fold_deg_90(rad_to_deg(std::atan2(double(s[3] - s[1]), double(s[2] - s[0]))));
}
double seg_len(const cv::Vec4f& s) { return std::hypot(double(s[2] - s[0]), double(s[3] - s[1])); }

// The sky mask without its holes: every pixel that is not background 4-connected to the image
// border (8-connected sky, 4-connected ground — the pairing findContours uses, so this is the
// filled outer contour, RETR_EXTERNAL + FILLED). 255 = inside.
void fill_holes(const cv::Mat& mask, cv::Mat& filled, std::vector<int>& stack) {
  const int W = mask.cols, H = mask.rows;
  filled.create(H, W, CV_8U);
  fill_u8(filled, 255);
  stack.clear();
  uint8_t* F = filled.data;  // continuous (created here)
  // Scanline flood fill of the background from the border: a popped seed grows into the whole
  // horizontal run of reachable background around it, and each run of reachable background
  // directly above or below that span gets one seed. The same set as a pixel-by-pixel
  // 4-connected fill, with a stack entry per run instead of per pixel. Entries are (y << 16 | x).
  auto reachable = [&](int x, int y) { return F[y * W + x] && !mask.ptr<uint8_t>(y)[x]; };
  auto seed = [&](int x, int y) {
    if (reachable(x, y)) stack.push_back(y << 16 | x);
  };
  auto seed_runs = [&](int x0, int x1, int y) {  // one seed per reachable run in [x0, x1] of row y
    const uint8_t* M = mask.ptr<uint8_t>(y);
    const uint8_t* Fr = F + size_t(y) * size_t(W);
    for (int x = x0; x <= x1; ++x) {
      if (Fr[x] && !M[x]) {
        stack.push_back(y << 16 | x);
        while (x + 1 <= x1 && Fr[x + 1] && !M[x + 1]) ++x;
      }
    }
  };
  for (int x = 0; x < W; ++x) {
    seed(x, 0);
    seed(x, H - 1);
  }
  for (int y = 1; y + 1 < H; ++y) {
    seed(0, y);
    seed(W - 1, y);
  }
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    const int x = v & 0xffff, y = v >> 16;
    if (!reachable(x, y)) continue;  // filled since it was pushed
    const uint8_t* M = mask.ptr<uint8_t>(y);
    uint8_t* Fr = F + size_t(y) * size_t(W);
    int x0 = x, x1 = x;
    while (x0 > 0 && Fr[x0 - 1] && !M[x0 - 1]) --x0;
    while (x1 + 1 < W && Fr[x1 + 1] && !M[x1 + 1]) ++x1;
    for (int i = x0; i <= x1; ++i) Fr[i] = 0;
    if (y > 0) seed_runs(x0, x1, y - 1);
    if (y + 1 < H) seed_runs(x0, x1, y + 1);
  }
}

}  // namespace

void outer_contour(const cv::Mat& sky_mask, cv::Mat& filled, cv::Mat& boundary, std::vector<int>& stack) {
  if (sky_mask.type() != CV_8UC1 || sky_mask.cols >= 65536 || sky_mask.rows >= 32768)
    throw Error("GHLD line extraction: expected an 8-bit single-channel sky mask under 65536 × 32768 px");
  const int W = sky_mask.cols, H = sky_mask.rows;
  fill_holes(sky_mask, filled, stack);
  boundary.create(H, W, CV_8U);
  fill_u8(boundary, 0);
  for (int y = 1; y + 1 < H; ++y) {
    const uint8_t* F = filled.ptr<uint8_t>(y);
    const uint8_t* Fu = filled.ptr<uint8_t>(y - 1);
    const uint8_t* Fd = filled.ptr<uint8_t>(y + 1);
    uint8_t* B = boundary.ptr<uint8_t>(y);
    for (int x = 1; x + 1 < W; ++x)
      if (F[x] && !(F[x - 1] & F[x + 1] & Fu[x] & Fd[x])) B[x] = 255;
  }
}

namespace {

// Step 2's 8-connected flood over the boundary image: pixels valued `from` become `to`; returns
// the part's size and its bounding box. Boundary pixels are never on the image border.
int flood_boundary(LineWorkspace& ws, int start, uint8_t from, uint8_t to, cv::Rect& bb) {
  const int W = ws.boundary.cols, H = ws.boundary.rows;
  uint8_t* Bd = ws.boundary.data;
  int n = 0, x0 = W, y0 = H, x1 = -1, y1 = -1;
  ws.stack.clear();
  Bd[start] = to;
  ws.stack.push_back(start);  // pixel indices: boundary pixels are few, one division each
  while (!ws.stack.empty()) {
    const int i = ws.stack.back();
    ws.stack.pop_back();
    ++n;
    const int y = i / W, x = i - y * W;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int j = (y + dy) * W + (x + dx);
        if (Bd[j] == from) {
          Bd[j] = to;
          ws.stack.push_back(j);
        }
      }
  }
  bb = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  return n;
}

// Step 2: label the boundary 8-connected and keep its largest part (the first in raster order
// among equals), or with `part` = kSecond the second largest, in out.boundary and, as 255, in
// ws.boundary; out.second_part_points is the second largest part's size. Visited pixels are
// marked 1, the kept part 2. Returns false (with the reason) when no part is long enough.
bool keep_boundary_part(const LineParams& p, BoundaryPart part, LineWorkspace& ws, LineResult& out, cv::Rect& bb) {
  const int n_px = ws.boundary.cols * ws.boundary.rows;
  const uint8_t* Bd = ws.boundary.data;
  int best_seed = -1, best_area = 0, second_seed = -1, second_area = 0;
  for (int i = 0; i < n_px; ++i)
    if (Bd[i] == 255) {
      cv::Rect unused;
      const int area = flood_boundary(ws, i, 255, 1, unused);
      if (area > best_area) {
        second_seed = best_seed, second_area = best_area;
        best_area = area;
        best_seed = i;
      } else if (area > second_area) {
        second_seed = i, second_area = area;
      }
    }
  out.second_part_points = second_area;
  if (part == BoundaryPart::kSecond) best_seed = second_seed, best_area = second_area;
  if (best_seed < 0 || best_area < p.min_boundary_points) {
    out.reason_code = best_seed < 0 ? Reason::kNoBoundary : Reason::kBoundaryTooShort;
    out.reason =
        best_seed < 0 ? "the sky component has no boundary inside the image" : "the sky-ground boundary is too short";
    return false;
  }
  flood_boundary(ws, best_seed, 1, 2, bb);
  out.boundary.reserve(size_t(best_area));
  for (int y = bb.y; y < bb.y + bb.height; ++y) {
    const uint8_t* B = ws.boundary.ptr<uint8_t>(y);
    for (int x = bb.x; x < bb.x + bb.width; ++x)
      if (B[x] == 2) out.boundary.emplace_back(x, y);
  }
  fill_u8(ws.boundary, 0);
  for (auto& q : out.boundary) ws.boundary.at<uint8_t>(int(q.y), int(q.x)) = 255;
  return true;
}

// Whether (x, y) lies in the band: the boundary dilated by the elliptic (2r+1)² neighbourhood.
// Only segment ends and midpoints are tested, so they are tested against the boundary directly
// instead of dilating it. LSD's rectangle ends may overshoot the crop by a pixel where a
// segment runs out of it, hence the clamp to the crop.
bool in_band(const LineWorkspace& ws, const cv::Rect& roi, int r, double x, double y) {
  const int W = ws.boundary.cols, H = ws.boundary.rows;
  const int xi = std::clamp(int(std::lround(x)), roi.x, roi.x + roi.width - 1);
  const int yi = std::clamp(int(std::lround(y)), roi.y, roi.y + roi.height - 1);
  for (int ky = 0; ky <= 2 * r; ++ky) {
    const int yy = yi + ky - r;
    if (yy < 0 || yy >= H) continue;
    const uint8_t* K = ws.band_kernel.ptr<uint8_t>(ky);
    const uint8_t* B = ws.boundary.ptr<uint8_t>(yy);
    for (int kx = 0; kx <= 2 * r; ++kx) {
      const int xx = xi + kx - r;
      if (K[kx] && xx >= 0 && xx < W && B[xx]) return true;
    }
  }
  return false;
}

// Step 3: LSD on the filled mask, over a crop around the kept boundary; segments kept where
// both ends and the midpoint lie in the band.
void segments_in_band(const LineParams& p, LineWorkspace& ws, const cv::Rect& bb, LineResult& out) {
  const int margin = int(std::ceil(p.band_px)) + 3;
  const cv::Rect roi = cv::Rect(bb.x - margin, bb.y - margin, bb.width + 2 * margin, bb.height + 2 * margin) &
                       cv::Rect(0, 0, ws.boundary.cols, ws.boundary.rows);
  const int r = int(std::ceil(p.band_px));
  if (ws.band_kernel.rows != 2 * r + 1)
    ws.band_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1});
  lsd_detect(ws.filled(roi), p.lsd, ws.lsd, ws.raw);
  for (auto s : ws.raw) {
    s[0] += float(roi.x);
    s[1] += float(roi.y);
    s[2] += float(roi.x);
    s[3] += float(roi.y);
    if (seg_len(s) < p.min_segment_length_px) continue;
    if (in_band(ws, roi, r, s[0], s[1]) && in_band(ws, roi, r, s[2], s[3]) &&
        in_band(ws, roi, r, 0.5 * (s[0] + s[2]), 0.5 * (s[1] + s[3])))
      out.segments.push_back(s);
  }
}

// Steps 4–5: angle, length and midpoint per segment; every segment's angle as a cluster centre,
// segment q adding (1 − |A_p − A_q| / (2·A_thr))·L_q to centre p when |A_p − A_q| < A_thr; the
// prediction, when there is one, supervises the choice. The best centre's members go to
// out.cluster.
void best_angle_cluster(const LineParams& p, const Line* prior, LineWorkspace& ws, LineResult& out) {
  const size_t m = out.segments.size();
  ws.angle_deg.resize(m);
  ws.length.resize(m);
  ws.mid.resize(m);
  const std::vector<double>& A = ws.angle_deg;
  for (size_t i = 0; i < m; ++i) {
    const auto& s = out.segments[i];
    ws.angle_deg[i] = segment_angle_deg(s);
    ws.length[i] = seg_len(s);
    ws.mid[i] = {0.5 * (s[0] + s[2]), 0.5 * (s[1] + s[3])};
  }
  size_t best_p = 0;
  double best_score = -1;
  for (size_t pi = 0; pi < m; ++pi) {
    double score = 0;
    for (size_t q = 0; q < m; ++q) {
      const double d = angle_diff_deg(A[pi], A[q]);
      if (d < p.a_thr_deg) score += (1.0 - d / (2.0 * p.a_thr_deg)) * ws.length[q];
    }
    if (prior) {
      const double da = angle_diff_deg(A[pi], prior->angle_deg()) / p.a_thr_deg;
      score *= 1.0 + p.prior_gain * std::exp(-0.5 * da * da);
    }
    if (score > best_score) {
      best_score = score;
      best_p = pi;
    }
  }
  for (size_t q = 0; q < m; ++q)
    if (angle_diff_deg(A[best_p], A[q]) < p.a_thr_deg) out.cluster.push_back(int(q));
}

// Step 6: RANSAC over the cluster. Minimal samples are each segment's own line and the lines
// through pairs of midpoints; with few candidates all are tried (deterministic). A hypothesis
// scores the length of the segments whose both ends lie within the threshold.
void ransac_inliers(const LineParams& p, LineWorkspace& ws, LineResult& out) {
  auto inliers_of = [&](const Line& h, std::vector<int>& idx) {
    idx.clear();
    double sc = 0;
    for (int q : out.cluster) {
      const auto& s = out.segments[size_t(q)];
      if (std::fabs(h.signed_distance({s[0], s[1]})) < p.ransac_threshold_px &&
          std::fabs(h.signed_distance({s[2], s[3]})) < p.ransac_threshold_px) {
        idx.push_back(q);
        sc += ws.length[size_t(q)];
      }
    }
    return sc;
  };
  double best_sc = -1;
  int tried = 0;
  auto try_h = [&](const Line& h) {
    ++tried;
    const double sc = inliers_of(h, ws.idx);
    if (sc > best_sc) {
      best_sc = sc;
      out.ransac_inliers = ws.idx;
    }
  };
  for (int q : out.cluster) {
    const auto& s = out.segments[size_t(q)];
    try_h(Line::through({s[0], s[1]}, {s[2], s[3]}));
  }
  for (size_t i = 0; i < out.cluster.size() && tried < p.ransac_max_hypotheses; ++i)
    for (size_t j = i + 1; j < out.cluster.size() && tried < p.ransac_max_hypotheses; ++j) {
      const auto a = ws.mid[size_t(out.cluster[i])], b = ws.mid[size_t(out.cluster[j])];
      if (cv::norm(a - b) > 1.0) try_h(Line::through(a, b));
    }
  if (out.ransac_inliers.empty()) out.ransac_inliers = out.cluster;
}

// Step 7: the length-weighted angle (on doubled angles, so that ±90° average correctly) and
// the length-weighted midpoint of the RANSAC inliers.
Line weighted_line(const LineWorkspace& ws, const LineResult& out) {
  double s2 = 0, c2 = 0, sw = 0;
  cv::Point2d pt(0, 0);
  for (int q : out.ransac_inliers) {
    const double a = deg_to_rad(ws.angle_deg[size_t(q)]), w = ws.length[size_t(q)];
    s2 += w * std::sin(2 * a);
    c2 += w * std::cos(2 * a);
    pt += w * ws.mid[size_t(q)];
    sw += w;
  }
  return Line::from_angle_point(0.5 * std::atan2(s2, c2), pt * (1.0 / sw));
}

// Beyond the paper: TLS on the boundary points in a shrinking band around the step-7 line;
// without a refit the boundary points within 2 px are its inliers.
void refine_in_band(const LineParams& p, LineWorkspace& ws, Line& line, LineResult& out) {
  const int longer = std::max(ws.boundary.cols, ws.boundary.rows);
  const BandFitParams band{p.refine_iterations, p.refine_band_px, p.refine_min_band_px, size_t(p.min_boundary_points),
                           p.refine_min_span_fraction * longer};
  fit_line_in_shrinking_band(out.boundary, band, ws.band_fit, line, out.inliers);
  if (out.inliers.empty()) {
    for (auto& q : out.boundary)
      if (std::fabs(line.signed_distance(q)) < 2.0) out.inliers.push_back(q);
  }
}

void reset(LineResult& out) {
  out.found = false;
  out.reason_code = Reason::kNone;
  out.reason.clear();
  out.line = Line{};
  out.boundary.clear();
  out.inliers.clear();
  out.segments.clear();
  out.cluster.clear();
  out.ransac_inliers.clear();
  out.support = 0;
  out.second_part_points = 0;
}

}  // namespace

void extract_horizon_line(const cv::Mat& sky_mask, const LineParams& p, LineWorkspace& ws, const Line* prior,
                          LineResult& out, BoundaryPart part) {
  reset(out);
  outer_contour(sky_mask, ws.filled, ws.boundary, ws.stack);  // step 1
  cv::Rect bb;
  if (!keep_boundary_part(p, part, ws, out, bb)) return;  // step 2
  segments_in_band(p, ws, bb, out);                       // step 3
  std::optional<Line> line;
  if (!out.segments.empty()) {
    best_angle_cluster(p, prior, ws, out);  // steps 4–5
    ransac_inliers(p, ws, out);             // step 6
    line = weighted_line(ws, out);          // step 7
  } else if (p.refine_iterations > 0) {
    // Beyond the paper: no straight segment at all (a ragged boundary) — start the refinement
    // from the TLS line of the whole boundary instead of giving up.
    line = fit_line_tls(out.boundary);
  }
  if (!line) {
    out.reason_code = Reason::kNoLineSegment;
    out.reason = "no line segment along the sky-ground boundary";
    return;
  }
  refine_in_band(p, ws, *line, out);
  // Sky side: the side where the mask has the larger sky fraction.
  out.line = orient_toward_mask(*line, ws.filled);
  out.support = boundary_support(out.line, out.boundary);
  out.found = true;
}

LineResult extract_horizon_line(const cv::Mat& sky_mask, const LineParams& params, LineWorkspace& ws, const Line* prior,
                                BoundaryPart part) {
  LineResult out;
  extract_horizon_line(sky_mask, params, ws, prior, out, part);
  return out;
}

}  // namespace horizon::ghld
