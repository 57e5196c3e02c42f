#include "image/dehaze.hpp"

#include "horizon/types.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace horizon::hsv {

void DehazeParams::validate() const {
  auto fail = [](const std::string& m) { throw Error("dehaze parameters: " + m); };
  if (!(sigma_fraction > 0 && sigma_fraction < 1)) fail("sigma_fraction must be in (0, 1)");
  if (!(patch_fraction > 0 && patch_fraction < 1)) fail("patch_fraction must be in (0, 1)");
  if (!(top_fraction > 0 && top_fraction <= 1)) fail("top_fraction must be in (0, 1]");
  if (!(omega > 0 && omega <= 1)) fail("omega must be in (0, 1]");
  if (!(t0 > 0 && t0 <= 1)) fail("t0 must be in (0, 1]");
  if (!(clear_percentile >= 0 && clear_percentile < 1)) fail("clear_percentile must be in [0, 1)");
  if (!(reflectance_gain <= 1)) fail("reflectance_gain must be <= 1 (< 0 = automatic)");
  if (work_divisor < 1 || work_divisor > 16) fail("work_divisor must be in [1, 16]");
}

namespace {

// dark(img / A)(x) = min over the patch of min over the channels of img_c / A_c.
void dark_channel(const cv::Mat& img, const cv::Vec3f& inv_a, int patch, DehazeWorkspace& ws, cv::Mat& out) {
  ws.channel_min.create(img.size(), CV_32FC1);
  for (int y = 0; y < img.rows; ++y) {
    const cv::Vec3f* p = img.ptr<cv::Vec3f>(y);
    float* m = ws.channel_min.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x) m[x] = std::min({p[x][0] * inv_a[0], p[x][1] * inv_a[1], p[x][2] * inv_a[2]});
  }
  min_filter_f32(ws.channel_min, patch, out, ws.filter);
}

// The k-th smallest value of a continuous CV_32FC1 map (a copy in ws.values is reordered).
float order_statistic(const cv::Mat& map, size_t k, std::vector<float>& values) {
  const float* v = map.ptr<float>();
  values.assign(v, v + map.total());
  std::nth_element(values.begin(), values.begin() + long(k), values.end());
  return values[k];
}

// A: the per-channel mean of L over the brightest `top_fraction` of dark(L), at least 1e-3.
cv::Vec3d atmospheric_light(const DehazeParams& p, DehazeWorkspace& ws) {
  const int n = ws.dark.rows * ws.dark.cols;
  const int top = std::max(1, int(std::ceil(p.top_fraction * n)));
  const float thr = order_statistic(ws.dark, size_t(n - top), ws.values);
  cv::Vec3d A(0, 0, 0);
  int cnt = 0;
  for (int y = 0; y < ws.dark.rows; ++y)
    for (int x = 0; x < ws.dark.cols; ++x)
      if (ws.dark.at<float>(y, x) >= thr) {
        const cv::Vec3f& l = ws.L.at<cv::Vec3f>(y, x);
        A += cv::Vec3d(l[0], l[1], l[2]);
        ++cnt;
      }
  A *= 1.0 / std::max(1, cnt);
  for (int c = 0; c < 3; ++c) A[c] = std::max(A[c], 1e-3);
  return A;
}

// t = 1 − ω·dark(L/A) (with the haze-free reference d0 taken out), at least t0.
void transmission(const DehazeParams& p, const cv::Vec3d& A, int patch, DehazeWorkspace& ws) {
  dark_channel(ws.L, cv::Vec3f(float(1 / A[0]), float(1 / A[1]), float(1 / A[2])), patch, ws, ws.t);
  double d0 = 0;
  if (p.clear_percentile > 0) {
    const size_t count = ws.t.total(), k = std::min(count - 1, size_t(p.clear_percentile * double(count)));
    d0 = std::clamp(double(order_statistic(ws.t, k, ws.values)), 0.0, 0.9);
  }
  float* t = ws.t.ptr<float>();
  const size_t n = ws.t.total();
  for (size_t i = 0; i < n; ++i) {
    const double haze = std::max(double(t[i]) - d0, 0.0) / (1.0 - d0);
    t[i] = float(std::max(1.0 - p.omega * haze, p.t0));
  }
}

// The weight of the equalised reflectance: reflectance_gain, or (< 0) from the haze (the median
// transmission over the pixels darker than the atmosphere) and the darkness of the frame.
double reflectance_weight(const DehazeParams& p, const cv::Vec3d& A, DehazeWorkspace& ws) {
  double weight = p.reflectance_gain;
  if (weight >= 0) return weight;
  const float dark_thr = float(0.85 * std::min({A[0], A[1], A[2]}));
  std::vector<float>& tg = ws.values;  // capacity for every pixel: no allocation
  tg.clear();
  for (int y = 0; y < ws.t.rows; ++y)
    for (int x = 0; x < ws.t.cols; ++x)
      if (ws.dark.at<float>(y, x) < dark_thr) tg.push_back(ws.t.at<float>(y, x));
  if (tg.empty() || tg.size() < size_t(0.05 * double(ws.t.total()))) {
    weight = 1.0;
  } else {
    std::nth_element(tg.begin(), tg.begin() + long(tg.size() / 2), tg.end());
    weight = std::clamp((0.8 - tg[tg.size() / 2]) / 0.4, 0.0, 1.0);
  }
  const cv::Scalar m = cv::mean(ws.L);
  const double mean_y = 0.114 * m[0] + 0.587 * m[1] + 0.299 * m[2];
  return std::max(weight, std::clamp((0.35 - mean_y) / 0.15, 0.0, 1.0));
}

// gain = L'/L per channel at the working resolution, where L' = (L − A)/t + A, and the luminance
// of L (both are upsampled to the input's resolution).
void illumination_gain(const cv::Vec3d& A, DehazeWorkspace& ws) {
  ws.gain_small.create(ws.L.size(), CV_32FC3);
  ws.y_L_small.create(ws.L.size(), CV_32FC1);
  for (int y = 0; y < ws.L.rows; ++y)
    for (int x = 0; x < ws.L.cols; ++x) {
      const cv::Vec3f l = ws.L.at<cv::Vec3f>(y, x);
      const float t = ws.t.at<float>(y, x);
      cv::Vec3f g;
      for (int c = 0; c < 3; ++c) {
        const float lp = std::max(0.0f, (l[c] - float(A[c])) / t + float(A[c]));
        g[c] = lp / l[c];
      }
      ws.gain_small.at<cv::Vec3f>(y, x) = g;
      ws.y_L_small.at<float>(y, x) = 0.114f * l[0] + 0.587f * l[1] + 0.299f * l[2];
    }
}

// Reflectance R = I/L at full resolution; its luminance ratio (mapped from [0, 2] to 8 bits) is
// histogram-equalised (2.1) into ws.y8, the ratio itself kept in ws.y_ratio.
void equalised_reflectance(const cv::Mat& bgr8, DehazeWorkspace& ws) {
  ws.y_ratio.create(bgr8.size(), CV_32F);
  ws.y8.create(bgr8.size(), CV_8U);
  for (int y = 0; y < bgr8.rows; ++y) {
    const cv::Vec3b* I = bgr8.ptr<cv::Vec3b>(y);
    const float* yl = ws.y_L.ptr<float>(y);
    float* r = ws.y_ratio.ptr<float>(y);
    uint8_t* r8 = ws.y8.ptr<uint8_t>(y);
    for (int x = 0; x < bgr8.cols; ++x) {
      const float yi = (0.114f * I[x][0] + 0.587f * I[x][1] + 0.299f * I[x][2]) / 255.0f;
      r[x] = yi / yl[x];
      r8[x] = cv::saturate_cast<uint8_t>(r[x] * 127.5f);  // [0, 2] → [0, 255]
    }
  }
  equalize_hist_u8(ws.y8);
}

// ws.out = I · gain · (the reflectance blended toward its equalised version by `weight`).
void recombine(const cv::Mat& bgr8, double weight, DehazeWorkspace& ws) {
  ws.out.create(bgr8.size(), CV_8UC3);
  const float gain_r = float(weight);
  float eq_of[256];  // the equalised ratio of each 8-bit code
  for (int v = 0; v < 256; ++v) eq_of[v] = float(v) / 127.5f;
  for (int y = 0; y < bgr8.rows; ++y) {
    const cv::Vec3b* I = bgr8.ptr<cv::Vec3b>(y);
    const cv::Vec3f* G = ws.gain.ptr<cv::Vec3f>(y);
    const float* r = ws.y_ratio.ptr<float>(y);
    const uint8_t* r8 = ws.y8.ptr<uint8_t>(y);
    cv::Vec3b* O = ws.out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr8.cols; ++x) {
      // Without the equalised blend (weight 0) the factor is 1 and needs no division.
      const float f = gain_r > 0 && r[x] > 1e-4f ? (1.0f - gain_r) + gain_r * eq_of[r8[x]] / r[x] : 1.0f;
      for (int c = 0; c < 3; ++c) O[x][c] = cv::saturate_cast<uint8_t>(I[x][c] * G[x][c] * f);
    }
  }
}

}  // namespace

cv::Mat dehaze(const cv::Mat& bgr8, const DehazeParams& p, DehazeWorkspace& ws, DehazeDiagnostics* diag) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3) throw Error("dehaze: expected an 8-bit 3-channel image");
  const int W = bgr8.cols, H = bgr8.rows, longer = std::max(W, H);
  const int div = std::max(1, std::min(p.work_divisor, std::min(W, H) / 8));
  const cv::Size small(std::max(1, W / div), std::max(1, H / div));

  // Illumination L = G_σ * I, at the working resolution (values in [1/255, 1]).
  downscale_area_f32(bgr8, small, 1.0f / 255.0f, ws.L, ws.area);
  const double sigma = std::max(0.5, p.sigma_fraction * longer / div);
  gaussian_blur_f32(ws.L, sigma, ws.filter);
  float* l = ws.L.ptr<float>();
  const size_t n = ws.L.total() * 3;
  for (size_t i = 0; i < n; ++i) l[i] = std::max(l[i], 1.0f / 255.0f);

  const int patch = std::max(1, int(std::lround(p.patch_fraction * longer / div)) | 1);
  dark_channel(ws.L, cv::Vec3f(1, 1, 1), patch, ws, ws.dark);
  const cv::Vec3d A = atmospheric_light(p, ws);
  transmission(p, A, patch, ws);
  const double weight = reflectance_weight(p, A, ws);
  illumination_gain(A, ws);
  resize_linear_f32(ws.gain_small, bgr8.size(), ws.gain, ws.filter);
  resize_linear_f32(ws.y_L_small, bgr8.size(), ws.y_L, ws.filter);
  equalised_reflectance(bgr8, ws);
  recombine(bgr8, weight, ws);
  if (diag) {
    diag->atmospheric_light = A;
    diag->mean_transmission = cv::mean(ws.t)[0];
    diag->reflectance_weight = weight;
  }
  return ws.out;
}

cv::Mat dehaze(const cv::Mat& bgr8, const DehazeParams& params, DehazeDiagnostics* diagnostics) {
  params.validate();
  DehazeWorkspace ws;
  return dehaze(bgr8, params, ws, diagnostics);
}

ImageQuality image_quality(const cv::Mat& bgr8) {
  ImageQuality q;
  cv::Mat g;
  cv::cvtColor(bgr8, g, cv::COLOR_BGR2GRAY);
  int hist[256] = {0};
  for (int y = 0; y < g.rows; ++y) {
    const uint8_t* r = g.ptr<uint8_t>(y);
    for (int x = 0; x < g.cols; ++x) ++hist[r[x]];
  }
  const double n = double(g.total());
  for (int h : hist)
    if (h) q.entropy_bits -= (h / n) * std::log2(h / n);
  cv::Scalar mean, sd;
  cv::meanStdDev(g, mean, sd);
  q.rms_contrast = sd[0] / 255.0;
  cv::Mat gx, gy, mag;
  cv::Sobel(g, gx, CV_32F, 1, 0, 3, 0.125);  // 1/8: a unit step is a unit gradient
  cv::Sobel(g, gy, CV_32F, 0, 1, 3, 0.125);
  cv::magnitude(gx, gy, mag);
  q.average_gradient = cv::mean(mag)[0] / std::sqrt(2.0);
  return q;
}

}  // namespace horizon::hsv
