// GHLD stage 1 (III-B): the modified graph segmentation.
#include "ghld/segment.hpp"
#include "horizon/sim.hpp"
#include "horizon/types.hpp"
#include "image/processing.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using namespace horizon::ghld;

namespace {
// Top: bright smooth sky; bottom: dark ground with texture; a vertical `ramp` of pixels between.
cv::Mat sky_over_ground(int W, int H, int ramp, uint64_t seed = 3) {
  cv::Mat g(H, W, CV_8U);
  cv::RNG rng(seed);
  const int y0 = H / 2 - ramp / 2;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double sky = 200 + 10.0 * y / H;
      const double ground = 60 + rng.uniform(-15, 15);
      double t = ramp > 0 ? std::clamp((y - y0) / double(ramp), 0.0, 1.0) : (y >= H / 2 ? 1.0 : 0.0);
      g.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(sky * (1 - t) + ground * t);
    }
  return g;
}

// The algorithm as the paper and [28] state it, without any of the speed work: every edge with
// its weight in a list, a stable sort by weight, every edge visited in the main loop and again
// in the post-processing, a plain union-find. The fast implementation (counting sort in two
// halves, the main loop stopping once no threshold can be met, the post-processing over the
// rejected edges only) must give exactly these labels.
cv::Mat reference_segmentation(const cv::Mat& g, const SegmentParams& p) {
  const int W = g.cols, H = g.rows;
  const int h = (p.d_n - 1) / 2, t = p.d_n - 1 - h;
  auto I = [&](int x, int y) { return int(g.at<uint8_t>(std::clamp(y, 0, H - 1), std::clamp(x, 0, W - 1))); };
  struct Edge {
    int w;
    uint32_t a, b;
  };
  std::vector<Edge> edges;
  const int dxs[4] = {1, 0, 1, 1}, dys[4] = {0, 1, 1, -1};
  for (int y = 0; y < H; ++y)
    for (int dir = 0; dir < (p.eight_connected ? 4 : 2); ++dir)
      for (int x = 0; x < W; ++x) {
        const int dx = dxs[dir], dy = dys[dir], qx = x + dx, qy = y + dy;
        if (qx >= W || qy < 0 || qy >= H) continue;
        const int w = std::abs(I(x - h * dx, y - h * dy) - I(qx + t * dx, qy + t * dy));
        edges.push_back({w, uint32_t(y * W + x), uint32_t(qy * W + qx)});
      }
  std::stable_sort(edges.begin(), edges.end(), [](const Edge& l, const Edge& r) { return l.w < r.w; });
  const size_t N = size_t(W) * size_t(H);
  std::vector<uint32_t> parent(N), size(N, 1);
  std::vector<float> int_w(N, 0.f), sum_w(N, 0.f), sum_i(N);
  for (size_t i = 0; i < N; ++i) {
    parent[i] = uint32_t(i);
    sum_i[i] = float(g.data[i]);
  }
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x];
    return x;
  };
  const float k = float(p.k), b = float(p.b);
  auto tau = [&](uint32_t r) { return int_w[r] + k / float(size[r]) + b; };
  auto mean_i = [&](uint32_t r) { return sum_i[r] / float(size[r]); };
  auto mean_w = [&](uint32_t r) { return size[r] > 1 ? sum_w[r] / float(size[r] - 1) : 0.f; };
  auto join = [&](uint32_t ra, uint32_t rb, float w) {
    if (size[ra] < size[rb]) std::swap(ra, rb);
    parent[rb] = ra;
    size[ra] += size[rb];
    int_w[ra] = std::max({int_w[ra], int_w[rb], w});
    sum_w[ra] += sum_w[rb] + w;
    sum_i[ra] += sum_i[rb];
  };
  for (const Edge& e : edges) {
    const uint32_t ra = find(e.a), rb = find(e.b);
    const float w = float(e.w);
    if (ra != rb && w < std::min(tau(ra), tau(rb)) && std::fabs(mean_i(ra) - mean_i(rb)) < float(p.thr_i) &&
        std::fabs(mean_w(ra) - mean_w(rb)) < float(p.thr_w))
      join(ra, rb, w);
  }
  for (const Edge& e : edges) {
    const uint32_t ra = find(e.a), rb = find(e.b);
    if (ra != rb && (size[ra] < uint32_t(p.thr_s) || size[rb] < uint32_t(p.thr_s))) join(ra, rb, float(e.w));
  }
  cv::Mat labels(H, W, CV_32S);
  std::vector<int> label_of(N, -1);
  int next = 0;
  for (size_t i = 0; i < N; ++i) {
    int& l = label_of[find(uint32_t(i))];
    if (l < 0) l = next++;
    labels.at<int32_t>(int(i / size_t(W)), int(i % size_t(W))) = l;
  }
  return labels;
}
}  // namespace

TEST(Segment, UniformImageIsOneComponent) {
  cv::Mat g(60, 80, CV_8U, cv::Scalar(128));
  const auto s = segment_graph(g, SegmentParams{});
  EXPECT_EQ(s.count, 1);
}

TEST(Segment, LabelsAreCompactAndComponentsAtLeastThrS) {
  const cv::Mat g = sky_over_ground(160, 100, 0);
  SegmentParams p;
  const auto s = segment_graph(g, p);
  ASSERT_GT(s.count, 1);
  std::vector<int> size(size_t(s.count), 0);
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) {
      const int l = s.labels.at<int>(y, x);
      ASSERT_GE(l, 0);
      ASSERT_LT(l, s.count);
      ++size[size_t(l)];
    }
  for (int n : size) EXPECT_GE(n, p.thr_s) << "post-processing must merge components below ThrS";
}

TEST(Segment, SkyIsOneComponentSeparateFromGround) {
  // With d_n = 3 every edge of the last sky row towards the rows above or below spans the step,
  // so that row forms its own thin strip along the edge; every other sky pixel is one component
  // and no ground pixel joins it.
  const cv::Mat g = sky_over_ground(160, 100, 0);
  const auto s = segment_graph(g, SegmentParams{});
  const int sky = s.labels.at<int>(5, 5);
  for (int y = 0; y < 49; ++y)
    for (int x = 0; x < 160; ++x) ASSERT_EQ(s.labels.at<int>(y, x), sky) << "at " << x << "," << y;
  for (int y = 50; y < 100; ++y)
    for (int x = 0; x < 160; ++x) ASSERT_NE(s.labels.at<int>(y, x), sky) << "at " << x << "," << y;
  // With d_n = 1 ([28]) there is no strip: the sky is exactly the top half.
  SegmentParams p;
  p.d_n = 1;
  const auto s1 = segment_graph(g, p);
  for (int x = 0; x < 160; ++x) EXPECT_EQ(s1.labels.at<int>(49, x), s1.labels.at<int>(0, 0));
}

TEST(Segment, DistanceDnKeepsASlowRampApart) {
  // A slow ramp (≈ 3 grey levels per pixel) between sky and ground: with d_n = 1 ([28]) each
  // edge weighs ≈ 3 < b + Int and the sky leaks into the ground; with d_n = 3 the weights
  // accumulate along the distance (≈ 9) and the boundary holds (III-B, modification 2).
  const cv::Mat g = sky_over_ground(160, 120, 48);
  SegmentParams p;
  p.thr_i = 1000;  // isolate the effect of d_n from the global intensity term
  p.thr_w = 1000;
  p.d_n = 1;
  const auto s1 = segment_graph(g, p);
  p.d_n = 3;
  const auto s3 = segment_graph(g, p);
  auto same = [](const Segmentation& s) { return s.labels.at<int>(2, 80) == s.labels.at<int>(117, 80); };
  EXPECT_TRUE(same(s1)) << "with d_n = 1 the ramp should not stop the merging";
  EXPECT_FALSE(same(s3)) << "with d_n = 3 the ramp should separate sky from ground";
}

TEST(Segment, GlobalIntensityTermStopsMergingAcrossAGentleGradient) {
  // 0.5 grey levels per pixel from 220 down to 100: every local edge is tiny, so without ThrI the
  // whole image is one component; with ThrI = 50 the two ends cannot merge (eq. (1), line 2).
  cv::Mat g(40, 240, CV_8U);
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) g.at<uint8_t>(y, x) = uint8_t(220 - x / 2);
  SegmentParams p;
  p.thr_i = 1000;
  EXPECT_EQ(segment_graph(g, p).count, 1);
  p.thr_i = 50;
  const auto s = segment_graph(g, p);
  EXPECT_NE(s.labels.at<int>(20, 0), s.labels.at<int>(20, 239));
}

TEST(Segment, WorkspaceReuseGivesIdenticalResults) {
  const cv::Mat a = sky_over_ground(160, 100, 10, 1), b = sky_over_ground(120, 90, 0, 2);
  SegmentWorkspace ws;
  const auto a1 = segment_graph(a, SegmentParams{}, ws);
  const cv::Mat a1_labels = a1.labels.clone();  // the result shares the workspace's buffer
  segment_graph(b, SegmentParams{}, ws);
  const auto a2 = segment_graph(a, SegmentParams{}, ws);
  EXPECT_EQ(a1.count, a2.count);
  EXPECT_EQ(cv::countNonZero(a1_labels != a2.labels), 0);
  // Same size again: the buffer is reused in place, and the answer is that of a fresh workspace.
  const uchar* buffer = a2.labels.data;
  const auto a3 = segment_graph(a, SegmentParams{}, ws);
  EXPECT_EQ(a3.labels.data, buffer);
  EXPECT_EQ(cv::countNonZero(segment_graph(a, SegmentParams{}).labels != a3.labels), 0);
}

TEST(Segment, SameLabelsAsTheStraightforwardAlgorithm) {
  // Rendered-like and noise images, odd sizes (the two scatter halves differ by a row), tiny
  // ones, and parameter sets where the main loop stops early or never does.
  std::vector<cv::Mat> images = {sky_over_ground(160, 100, 10, 1), sky_over_ground(97, 61, 0, 2),
                                 sky_over_ground(33, 7, 3, 3), sky_over_ground(5, 1, 0, 4)};
  for (uint64_t seed : {5u, 6u}) {
    cv::Mat noise(51, 77, CV_8U);
    cv::RNG(seed).fill(noise, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(noise, noise, {5, 5}, seed == 5 ? 0.8 : 2.0);
    images.push_back(noise);
  }
  std::vector<SegmentParams> params(5);
  params[1].d_n = 1;
  params[2].k = 0;
  params[2].b = 0;  // every threshold is Int(C): weight-0 edges cannot merge, the loop stops at once
  params[3].k = 400;
  params[3].b = 40;  // thresholds far above every weight: the main loop never stops early
  params[3].thr_w = 300;
  params[4].eight_connected = false;
  params[4].thr_s = 1;
  SegmentWorkspace ws;
  for (size_t i = 0; i < images.size(); ++i)
    for (size_t j = 0; j < params.size(); ++j) {
      const cv::Mat expected = reference_segmentation(images[i], params[j]);
      const Segmentation got = segment_graph(images[i], params[j], ws);
      double max_label = 0;
      cv::minMaxLoc(expected, nullptr, &max_label);
      EXPECT_EQ(got.count, int(max_label) + 1) << "image " << i << ", parameters " << j;
      EXPECT_EQ(cv::countNonZero(got.labels != expected), 0) << "image " << i << ", parameters " << j;
    }
}

TEST(Segment, RejectsInvalidParameters) {
  SegmentParams p;
  p.d_n = 0;
  EXPECT_THROW(p.validate(), horizon::Error);
  p = SegmentParams{};
  p.k = std::nan("");
  EXPECT_THROW(p.validate(), horizon::Error);
  cv::Mat colour(10, 10, CV_8UC3);
  EXPECT_THROW(segment_graph(colour, SegmentParams{}), horizon::Error);
}
