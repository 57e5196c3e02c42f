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

// dark(img)(x) = min over the patch of min over the channels.
void dark_channel(const cv::Mat& img, const cv::Mat& kernel, cv::Mat& out) {
  cv::Mat ch[3];
  cv::split(img, ch);
  cv::min(ch[0], ch[1], out);
  cv::min(out, ch[2], out);
  cv::erode(out, out, kernel);
}

// A: the per-channel mean of L over the brightest `top_fraction` of dark(L), at least 1e-3.
cv::Vec3d atmospheric_light(const DehazeParams& p, DehazeWorkspace& ws) {
  const int n = ws.dark.rows * ws.dark.cols;
  const int top = std::max(1, int(std::ceil(p.top_fraction * n)));
  std::vector<float> v(ws.dark.begin<float>(), ws.dark.end<float>());
  std::nth_element(v.begin(), v.begin() + (n - top), v.end());
  const float thr = v[size_t(n - top)];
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
void transmission(const DehazeParams& p, const cv::Vec3d& A, const cv::Mat& kernel, DehazeWorkspace& ws) {
  cv::Mat LA;
  cv::multiply(ws.L, cv::Scalar(1 / A[0], 1 / A[1], 1 / A[2]), LA);
  dark_channel(LA, kernel, ws.t);
  if (p.clear_percentile > 0) {
    std::vector<float> dv(ws.t.begin<float>(), ws.t.end<float>());
    const size_t k = std::min(dv.size() - 1, size_t(p.clear_percentile * double(dv.size())));
    std::nth_element(dv.begin(), dv.begin() + long(k), dv.end());
    const double d0 = std::clamp(double(dv[k]), 0.0, 0.9);
    ws.t = cv::max(ws.t - d0, 0.0) / (1.0 - d0);
  }
  ws.t = 1.0 - p.omega * ws.t;
  cv::max(ws.t, p.t0, ws.t);
}

// The weight of the equalised reflectance: reflectance_gain, or (< 0) from the haze (the median
// transmission over the pixels darker than the atmosphere) and the darkness of the frame.
double reflectance_weight(const DehazeParams& p, const cv::Vec3d& A, const DehazeWorkspace& ws) {
  double weight = p.reflectance_gain;
  if (weight >= 0) return weight;
  const float dark_thr = float(0.85 * std::min({A[0], A[1], A[2]}));
  std::vector<float> tg;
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

// gain = L'/L per channel at the working resolution, where L' = (L − A)/t + A.
void illumination_gain(const cv::Vec3d& A, DehazeWorkspace& ws) {
  ws.gain_small.create(ws.L.size(), CV_32FC3);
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
    }
}

// Reflectance R = I/L at full resolution; its luminance ratio (mapped from [0, 2] to 8 bits) is
// histogram-equalised (2.1) into ws.y8, the ratio itself kept in ws.y_ratio.
void equalised_reflectance(const cv::Mat& bgr8, const cv::Mat& L_full, DehazeWorkspace& ws) {
  ws.y_ratio.create(bgr8.size(), CV_32F);
  ws.y8.create(bgr8.size(), CV_8U);
  for (int y = 0; y < bgr8.rows; ++y) {
    const cv::Vec3b* I = bgr8.ptr<cv::Vec3b>(y);
    const cv::Vec3f* L = L_full.ptr<cv::Vec3f>(y);
    float* r = ws.y_ratio.ptr<float>(y);
    uint8_t* r8 = ws.y8.ptr<uint8_t>(y);
    for (int x = 0; x < bgr8.cols; ++x) {
      const float yi = (0.114f * I[x][0] + 0.587f * I[x][1] + 0.299f * I[x][2]) / 255.0f;
      const float yl = 0.114f * L[x][0] + 0.587f * L[x][1] + 0.299f * L[x][2];
      r[x] = yi / yl;
      r8[x] = cv::saturate_cast<uint8_t>(r[x] * 127.5f);  // [0, 2] → [0, 255]
    }
  }
  cv::equalizeHist(ws.y8, ws.y8);
}

// output = I · gain · (the reflectance blended toward its equalised version by `weight`).
cv::Mat recombine(const cv::Mat& bgr8, double weight, const DehazeWorkspace& ws) {
  cv::Mat out(bgr8.size(), CV_8UC3);
  const float gain_r = float(weight);
  for (int y = 0; y < bgr8.rows; ++y) {
    const cv::Vec3b* I = bgr8.ptr<cv::Vec3b>(y);
    const cv::Vec3f* G = ws.gain.ptr<cv::Vec3f>(y);
    const float* r = ws.y_ratio.ptr<float>(y);
    const uint8_t* r8 = ws.y8.ptr<uint8_t>(y);
    cv::Vec3b* O = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr8.cols; ++x) {
      const float eq = r8[x] / 127.5f;
      const float f = r[x] > 1e-4f ? (1.0f - gain_r) + gain_r * eq / r[x] : 1.0f;
      for (int c = 0; c < 3; ++c) O[x][c] = cv::saturate_cast<uint8_t>(I[x][c] * G[x][c] * f);
    }
  }
  return out;
}

}  // namespace

cv::Mat dehaze(const cv::Mat& bgr8, const DehazeParams& p, DehazeWorkspace& ws, DehazeDiagnostics* diag) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3) throw Error("dehaze: expected an 8-bit 3-channel image");
  const int W = bgr8.cols, H = bgr8.rows, longer = std::max(W, H);
  const int div = std::max(1, std::min(p.work_divisor, std::min(W, H) / 8));
  const cv::Size small(std::max(1, W / div), std::max(1, H / div));

  // Illumination L = G_σ * I, at the working resolution (values in [0, 1]).
  cv::resize(bgr8, ws.small, small, 0, 0, cv::INTER_AREA);
  ws.small.convertTo(ws.L, CV_32FC3, 1.0 / 255.0);
  const double sigma = std::max(0.5, p.sigma_fraction * longer / div);
  cv::GaussianBlur(ws.L, ws.L, cv::Size(), sigma, sigma, cv::BORDER_REFLECT);
  cv::max(ws.L, 1.0 / 255.0, ws.L);

  const int patch = std::max(1, int(std::lround(p.patch_fraction * longer / div)) | 1);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {patch, patch});
  dark_channel(ws.L, kernel, ws.dark);
  const cv::Vec3d A = atmospheric_light(p, ws);
  transmission(p, A, kernel, ws);
  const double weight = reflectance_weight(p, A, ws);
  illumination_gain(A, ws);
  cv::resize(ws.gain_small, ws.gain, bgr8.size(), 0, 0, cv::INTER_LINEAR);
  cv::Mat L_full;
  cv::resize(ws.L, L_full, bgr8.size(), 0, 0, cv::INTER_LINEAR);
  equalised_reflectance(bgr8, L_full, ws);
  cv::Mat out = recombine(bgr8, weight, ws);
  if (diag) {
    diag->atmospheric_light = A;
    diag->mean_transmission = cv::mean(ws.t)[0];
    diag->reflectance_weight = weight;
  }
  return out;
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
