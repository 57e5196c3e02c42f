#include "ghld/sky_grow.hpp"

#include "horizon/types.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <deque>

namespace horizon::ghld {

void SkyGrowParams::validate() const {
  if (!(max_texture >= 0)) throw Error("GHLD sky growing: max_texture must be >= 0");
  if (!std::isfinite(otsu_margin)) throw Error("GHLD sky growing: otsu_margin must be finite");
}

cv::Mat grow_sky(const Segmentation& seg, const cv::Mat& gray8, const CascadeResult& cas, const SkyGrowParams& p) {
  p.validate();
  const int n = seg.count, W = gray8.cols, H = gray8.rows;
  if (!p.enabled || !cas.found) return seg.labels == cas.sky.label;

  // Texture per component and the adjacency between components, in one pass.
  std::vector<double> tex_sum(size_t(n), 0.0);
  std::vector<long long> tex_n(size_t(n), 0);
  std::vector<std::vector<int>> adj(static_cast<size_t>(n));
  auto link = [&](int a, int b) {
    auto& v = adj[size_t(a)];
    if (std::find(v.begin(), v.end(), b) == v.end()) {
      v.push_back(b);
      adj[size_t(b)].push_back(a);
    }
  };
  for (int y = 0; y < H; ++y) {
    const int32_t* L = seg.labels.ptr<int32_t>(y);
    const int32_t* Ld = y + 1 < H ? seg.labels.ptr<int32_t>(y + 1) : nullptr;
    const uint8_t* G = gray8.ptr<uint8_t>(y);
    const uint8_t* Gd = y + 1 < H ? gray8.ptr<uint8_t>(y + 1) : nullptr;
    for (int x = 0; x < W; ++x) {
      const int l = L[x];
      if (x + 1 < W) {
        if (L[x + 1] == l) { tex_sum[size_t(l)] += std::abs(int(G[x + 1]) - int(G[x])); ++tex_n[size_t(l)]; }
        else if (L[x + 1] != L[x]) link(l, L[x + 1]);
      }
      if (Ld) {
        if (Ld[x] == l) { tex_sum[size_t(l)] += std::abs(int(Gd[x]) - int(G[x])); ++tex_n[size_t(l)]; }
        else link(l, Ld[x]);
      }
    }
  }
  cv::Mat dummy;
  const double otsu = cv::threshold(gray8, dummy, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU) + p.otsu_margin;

  std::vector<uint8_t> sky(size_t(n), 0);
  std::deque<int> queue{cas.sky.label};
  sky[size_t(cas.sky.label)] = 1;
  while (!queue.empty()) {
    const int c = queue.front();
    queue.pop_front();
    for (int nb : adj[size_t(c)]) {
      if (sky[size_t(nb)]) continue;
      const auto& st = cas.components[size_t(nb)];
      const double tex = tex_n[size_t(nb)] ? tex_sum[size_t(nb)] / double(tex_n[size_t(nb)]) : 0.0;
      if (st.mean_intensity >= otsu && tex <= p.max_texture) {
        sky[size_t(nb)] = 1;
        queue.push_back(nb);
      }
    }
  }
  cv::Mat mask(H, W, CV_8U);
  for (int y = 0; y < H; ++y) {
    const int32_t* L = seg.labels.ptr<int32_t>(y);
    uint8_t* M = mask.ptr<uint8_t>(y);
    for (int x = 0; x < W; ++x) M[x] = sky[size_t(L[x])] ? 255 : 0;
  }
  return mask;
}

}  // namespace horizon::ghld
