#include "ghld/cascade.hpp"

#include "horizon/types.hpp"

#include <algorithm>
#include <climits>

namespace horizon::ghld {

void CascadeParams::validate() const {
  if (!(size_fraction >= 0 && size_fraction <= 1)) throw Error("GHLD cascade: size_fraction must be in [0, 1]");
  if (!(thr_score >= 0 && thr_score <= 1)) throw Error("GHLD cascade: thr_score must be in [0, 1]");
  if (!(thin_sky_fraction >= 0 && thin_sky_fraction <= size_fraction))
    throw Error("GHLD cascade: thin_sky_fraction must be in [0, size_fraction]");
}

namespace {

// Per-component sums in one pass. Labels are constant along long runs of a row: accumulate run
// by run (sum of x over a run [x0, x1) is (x0 + x1 − 1)·len / 2; its border pixels are all of it
// on the first and last row, else its ends at columns 0 and W − 1). Returns the sum of grey levels.
long long accumulate_runs(const Segmentation& seg, const cv::Mat& gray8, CascadeWorkspace& ws) {
  const int W = gray8.cols, H = gray8.rows;
  ws.acc.assign(size_t(std::max(seg.count, 0)), CascadeWorkspace::Acc{0, 0, 0, 0, 0, INT_MAX, INT_MAX, -1, -1});
  CascadeWorkspace::Acc* acc = ws.acc.data();
  long long total_i = 0;
  for (int y = 0; y < H; ++y) {
    const int32_t* L = seg.labels.ptr<int32_t>(y);
    const uint8_t* G = gray8.ptr<uint8_t>(y);
    const bool edge_row = (y == 0 || y == H - 1);
    int x0 = 0;
    while (x0 < W) {
      const int32_t l = L[x0];
      int x1 = x0 + 1;
      long long si = G[x0];
      while (x1 < W && L[x1] == l) si += G[x1++];
      CascadeWorkspace::Acc& a = acc[size_t(l)];
      const long long len = x1 - x0;
      a.size += len;
      a.sx += (static_cast<long long>(x0) + x1 - 1) * len / 2;
      a.sy += len * y;
      a.si += si;
      total_i += si;
      a.border += edge_row ? len : (x0 == 0) + (x1 == W);
      a.x0 = std::min(a.x0, x0);
      a.x1 = std::max(a.x1, x1 - 1);
      a.y0 = std::min(a.y0, y);
      a.y1 = std::max(a.y1, y);
      x0 = x1;
    }
  }
  return total_i;
}

// The statistics of every component from its sums.
void component_stats(const CascadeWorkspace& ws, CascadeResult& out) {
  out.components.resize(ws.acc.size());
  for (size_t i = 0; i < ws.acc.size(); ++i) {
    const CascadeWorkspace::Acc& a = ws.acc[i];
    ComponentStats& c = out.components[i];
    c = ComponentStats{};
    c.label = int(i);
    c.size = int(a.size);
    if (a.size > 0) {
      c.centroid = {double(a.sx) / a.size, double(a.sy) / a.size};
      c.mean_intensity = double(a.si) / a.size;
      c.bbox = cv::Rect(a.x0, a.y0, a.x1 - a.x0 + 1, a.y1 - a.y0 + 1);
    }
    c.border_pixels = int(a.border);
  }
}

// Eq. (3), the maxima taken over all components or (score_over_survivors) over those that pass
// the boundary, size and intensity filters.
void score_components(const CascadeParams& p, double min_size, CascadeResult& out) {
  auto plausible = [&](const ComponentStats& c) {
    return c.border_pixels > 0 && c.size >= min_size && c.mean_intensity > out.image_mean;
  };
  double max_s = 0, max_i = 0, max_b = 0;
  for (const auto& c : out.components) {
    if (p.score_over_survivors && !plausible(c)) continue;
    max_s = std::max(max_s, double(c.size));
    max_i = std::max(max_i, c.mean_intensity);
    max_b = std::max(max_b, double(c.border_pixels));
  }
  for (auto& c : out.components) {
    c.score = ((max_s > 0 ? c.size / max_s : 0) + (max_i > 0 ? c.mean_intensity / max_i : 0) +
               (max_b > 0 ? c.border_pixels / max_b : 0)) /
              3.0;
  }
}

// The cascade, in the paper's order, remembering which filter emptied the candidate set.
void run_filters(const CascadeParams& p, double min_size, CascadeWorkspace& ws, CascadeResult& out) {
  std::vector<const ComponentStats*>& cand = ws.cand;
  cand.clear();
  for (const auto& c : out.components)
    if (c.border_pixels > 0) cand.push_back(&c);
  auto keep = [&](auto pred, Reason code, const char* why) {
    if (cand.empty()) return;
    std::vector<const ComponentStats*>& next = ws.next;
    next.clear();
    for (auto* c : cand)
      if (pred(*c)) next.push_back(c);
    if (next.empty()) {
      out.reason_code = code;
      out.reason = why;
    }
    cand.swap(next);
  };
  if (cand.empty()) {
    out.reason_code = Reason::kNoBorderComponent;
    out.reason = "no component touches the image border";
  }
  keep([&](const ComponentStats& c) { return c.size >= min_size; }, Reason::kSizeFilter,
       "no border component covers a tenth of the image (size filter)");
  keep([&](const ComponentStats& c) { return c.mean_intensity > out.image_mean; }, Reason::kIntensityFilter,
       "no large border component is brighter than the image mean (intensity filter)");
  keep([&](const ComponentStats& c) { return c.score >= p.thr_score; }, Reason::kScoreFilter,
       "no bright border component reaches the score threshold (score filter)");
}

// Scoring and filters at one size threshold; true when a sky component was found.
bool run_pass(const CascadeParams& p, double min_size, CascadeWorkspace& ws, CascadeResult& out) {
  out.found = false;
  out.sky = ComponentStats{};
  out.reason_code = Reason::kNone;
  out.reason.clear();
  score_components(p, min_size, out);
  run_filters(p, min_size, ws, out);
  if (ws.cand.empty()) return false;
  const ComponentStats* best =
      *std::max_element(ws.cand.begin(), ws.cand.end(), [](auto* a, auto* b) { return a->score < b->score; });
  out.found = true;
  out.sky = *best;
  return true;
}

// The rival sky of CascadeResult::rival: brighter than the chosen one, at least min_size.
void find_rival(const CascadeParams& p, double min_size, CascadeResult& out) {
  out.rival_found = false;
  auto plausible = [&](const ComponentStats& c) {
    return c.border_pixels > 0 && c.size >= min_size && c.mean_intensity > out.image_mean;
  };
  double max_s = 0, max_i = 0, max_b = 0;
  const ComponentStats* best = nullptr;
  for (const auto& c : out.components) {
    if (!plausible(c)) continue;
    max_s = std::max(max_s, double(c.size));
    max_i = std::max(max_i, c.mean_intensity);
    max_b = std::max(max_b, double(c.border_pixels));
    if (c.label != out.sky.label && c.mean_intensity > out.sky.mean_intensity &&
        (!best || c.mean_intensity > best->mean_intensity))
      best = &c;
  }
  if (!best) return;
  out.rival = *best;
  out.rival.score = (best->size / max_s + best->mean_intensity / max_i + best->border_pixels / max_b) / 3.0;
  out.rival_found = out.rival.score >= p.thr_score;
}

}  // namespace

void cascade_filter(const Segmentation& seg, const cv::Mat& gray8, const CascadeParams& p, CascadeWorkspace& ws,
                    CascadeResult& out) {
  out.thin_sky = false;
  out.rival_found = false;
  out.rival = ComponentStats{};
  const int W = gray8.cols, H = gray8.rows;
  const long long total_i = accumulate_runs(seg, gray8, ws);
  out.image_mean = double(total_i) / double(std::max(1, W * H));
  component_stats(ws, out);
  const bool found = run_pass(p, p.size_fraction * double(W) * double(H), ws, out);
  if (found && p.thin_sky_fraction > 0) find_rival(p, p.thin_sky_fraction * double(W) * double(H), out);
  if (!found && p.thin_sky_fraction > 0) {
    const Reason code = out.reason_code;
    ws.first_reason.swap(out.reason);
    out.thin_sky = run_pass(p, p.thin_sky_fraction * double(W) * double(H), ws, out);
    if (!out.thin_sky) {  // the paper's pass says why
      out.reason_code = code;
      out.reason.swap(ws.first_reason);
    }
  }
}

CascadeResult cascade_filter(const Segmentation& seg, const cv::Mat& gray8, const CascadeParams& params) {
  CascadeWorkspace ws;
  CascadeResult out;
  cascade_filter(seg, gray8, params, ws, out);
  return out;
}

bool is_grey_frame(const cv::Mat& bgr8) {
  constexpr int kStride = 7;  // a sample of the pixels is enough for a frame-wide share
  // A pixel has colour when |B − G| + |G − R| reaches this (grey levels): a grey camera's noise
  // and JPEG stay under it.
  constexpr int kMinChroma = 6;
  // An overlay drawn in colour over a grey camera's image (an OSD's text, gauges, a recording
  // dot) covers a few per cent of the frame; a colour camera's scene has colour over most of it.
  constexpr double kMaxColourShare = 0.10;
  int64_t coloured = 0, n = 0;
  for (int y = 0; y < bgr8.rows; y += kStride) {
    const cv::Vec3b* row = bgr8.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr8.cols; x += kStride, ++n)
      coloured += std::abs(int(row[x][0]) - int(row[x][1])) + std::abs(int(row[x][1]) - int(row[x][2])) >= kMinChroma;
  }
  return n > 0 && double(coloured) < kMaxColourShare * double(n);
}

}  // namespace horizon::ghld
