#include "ghld/sky_beyond.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace horizon::ghld {

namespace {

enum Edge : uint8_t { kTop = 1, kBottom = 2, kLeft = 4, kRight = 8 };

// The edges of the image that `hit(x, y)` is true on.
template <class Hit>
uint8_t edges_touched(cv::Size s, Hit hit) {
  uint8_t e = 0;
  for (int x = 0; x < s.width; ++x) {
    if (hit(x, 0)) e |= kTop;
    if (hit(x, s.height - 1)) e |= kBottom;
  }
  for (int y = 0; y < s.height; ++y) {
    if (hit(0, y)) e |= kLeft;
    if (hit(s.width - 1, y)) e |= kRight;
  }
  return e;
}

// The L1 distance between the mean chromaticities of the input pixels under component `label`
// and under the sky mask, each processing pixel read at its centre's input pixel.
double chroma_step(const Segmentation& seg, int label, const cv::Mat& sky_mask, const cv::Mat& bgr8,
                   const ProcessingScale& scale) {
  cv::Vec3d piece(0, 0, 0), sky(0, 0, 0);
  for (int y = 0; y < seg.labels.rows; ++y) {
    const int* l = seg.labels.ptr<int>(y);
    const uint8_t* m = sky_mask.ptr<uint8_t>(y);
    const int yi = std::clamp(int(std::lround(scale.to_input({0.0, double(y)}).y)), 0, bgr8.rows - 1);
    const cv::Vec3b* row = bgr8.ptr<cv::Vec3b>(yi);
    for (int x = 0; x < seg.labels.cols; ++x) {
      if (l[x] != label && !m[x]) continue;
      const int xi = std::clamp(int(std::lround(scale.to_input({double(x), 0.0}).x)), 0, bgr8.cols - 1);
      const cv::Vec3d v(row[xi][0], row[xi][1], row[xi][2]);
      (l[x] == label ? piece : sky) += v;
    }
  }
  const double sp = piece[0] + piece[1] + piece[2], ss = sky[0] + sky[1] + sky[2];
  if (!(sp > 0 && ss > 0)) return 1.0;
  double d = 0;
  for (int c = 0; c < 3; ++c) d += std::fabs(piece[c] / sp - sky[c] / ss);
  return d;
}

}  // namespace

void SkyBeyondParams::validate() const {
  if (!(min_size_fraction > 0 && min_size_fraction < 1))
    throw Error("GHLD sky_beyond: min_size_fraction must be in (0, 1)");
  if (!(min_distance_fraction >= 0 && min_distance_fraction < 1))
    throw Error("GHLD sky_beyond: min_distance_fraction must be in [0, 1)");
  if (!(max_level_step > 0 && max_level_step <= 1)) throw Error("GHLD sky_beyond: max_level_step must be in (0, 1]");
  if (!(max_chroma_step > 0 && max_chroma_step <= 2)) throw Error("GHLD sky_beyond: max_chroma_step must be in (0, 2]");
}

SkyBeyond find_sky_beyond(const Segmentation& seg, const CascadeResult& cascade, const cv::Mat& gray8,
                          const cv::Mat& sky_mask, const Line& line, const cv::Mat& bgr8, const ProcessingScale& scale,
                          const SkyBeyondParams& params) {
  SkyBeyond best;
  const double n = double(gray8.total()), h = gray8.rows;
  double sky_mean = -1, contrast = 0;  // the sky's mean level, read once a piece needs it
  uint8_t sky_edges = 0;
  for (const ComponentStats& c : cascade.components) {
    if (c.border_pixels == 0 || c.size < params.min_size_fraction * n) continue;
    const double beyond = -(line.a * c.centroid.x + line.b * c.centroid.y + line.c) / h;
    if (beyond < params.min_distance_fraction) continue;
    const int cx = std::clamp(int(std::lround(c.centroid.x)), 0, sky_mask.cols - 1);
    const int cy = std::clamp(int(std::lround(c.centroid.y)), 0, sky_mask.rows - 1);
    if (sky_mask.at<uint8_t>(cy, cx)) continue;  // grown into the sky: the mask's own test
    if (sky_mean < 0) {
      sky_mean = cv::mean(gray8, sky_mask)[0];
      contrast = sky_mean - cascade.image_mean;
    }
    if (!(contrast > 0)) return best;  // a sky no brighter than the frame: nothing to compare with
    const double step = std::fabs(c.mean_intensity - sky_mean) / contrast;
    if (step > params.max_level_step) continue;
    if (!sky_edges)
      sky_edges = edges_touched(sky_mask.size(), [&](int x, int y) { return sky_mask.at<uint8_t>(y, x) != 0; });
    const uint8_t e =
        edges_touched(seg.labels.size(), [&](int x, int y) { return seg.labels.at<int>(y, x) == c.label; });
    if (!(e & sky_edges)) continue;  // on the frame's far side from the sky, where the ground is
    const double chroma = chroma_step(seg, c.label, sky_mask, bgr8, scale);
    if (chroma > params.max_chroma_step) continue;
    if (best.found && c.size <= best.size_fraction * n) continue;
    best = {true, c.size / n, beyond};
  }
  return best;
}

}  // namespace horizon::ghld
