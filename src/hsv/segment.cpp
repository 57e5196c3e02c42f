#include "hsv/segment.hpp"

#include "horizon/types.hpp"
#include "image/processing.hpp"

#include <opencv2/imgproc.hpp>

namespace horizon::hsv {

void HsvSegmentParams::validate() const {
  auto fail = [](const std::string& m) { throw Error("HSV segmentation parameters: " + m); };
  if (!(h_min >= 0 && h_max <= 1 && h_min < h_max)) fail("need 0 <= h_min < h_max <= 1");
  if (!(s_min >= 0 && s_max <= 1 && s_min < s_max)) fail("need 0 <= s_min < s_max <= 1");
  if (window < 3 || window % 2 == 0) fail("window must be odd and >= 3");
  if (!(v_margin_max >= 0 && v_sigma_ref > 0 && v_min >= 0)) fail("V threshold parameters must be >= 0");
  if (bilateral_d < 0 || close_size < 0) fail("filter sizes must be >= 0");
}

namespace {

// T(x) = med − m_max·(1 − min(1, σ/σ_ref)), in V units of [0, 1], bilateral-smoothed into ws.thr_s.
void v_threshold(const cv::Mat& V, const HsvSegmentParams& p, HsvWorkspace& ws) {
  const int w = std::min(p.window, (std::min(V.cols, V.rows) - 1) | 1);
  median_blur_u8(V, std::max(3, w), ws.med, ws.median_padded);  // = cv::medianBlur
  cv::Mat Vf;
  V.convertTo(Vf, CV_32F, 1.0 / 255.0);
  cv::boxFilter(Vf, ws.mean, CV_32F, {w, w});
  cv::boxFilter(Vf.mul(Vf), ws.sq, CV_32F, {w, w});
  ws.thr.create(V.size(), CV_32F);
  for (int y = 0; y < V.rows; ++y) {
    const float* m = ws.mean.ptr<float>(y);
    const float* q = ws.sq.ptr<float>(y);
    const uint8_t* md = ws.med.ptr<uint8_t>(y);
    float* t = ws.thr.ptr<float>(y);
    for (int x = 0; x < V.cols; ++x) {
      const float sd = std::sqrt(std::max(0.0f, q[x] - m[x] * m[x]));
      const float margin = float(p.v_margin_max) * (1.0f - std::min(1.0f, sd / float(p.v_sigma_ref)));
      t[x] = md[x] / 255.0f - margin;
    }
  }
  if (p.bilateral_d > 0) {
    cv::bilateralFilter(ws.thr, ws.thr_s, p.bilateral_d, p.bilateral_sigma_color, p.bilateral_sigma_space);
  } else {
    ws.thr.copyTo(ws.thr_s);
  }
}

// The HSV ranges in OpenCV's 8-bit units (H in [0, 180), S in [0, 255]).
struct HsvRange {
  int h0, h1, s0, s1;
};
HsvRange hsv_range(const HsvSegmentParams& p) {
  return {int(std::ceil(p.h_min * 180 - 1e-9)), int(std::floor(p.h_max * 180 + 1e-9)),
          int(std::ceil(p.s_min * 255 - 1e-9)), int(std::floor(p.s_max * 255 + 1e-9))};
}

// The colour rule and V ≥ T(x), V ≥ v_min, into ws.mask.
void blue_mask(const HsvSegmentParams& p, const HsvRange& r, HsvWorkspace& ws) {
  const cv::Mat& V = ws.ch[2];
  ws.mask.create(V.size(), CV_8U);
  for (int y = 0; y < V.rows; ++y) {
    const uint8_t* H = ws.ch[0].ptr<uint8_t>(y);
    const uint8_t* S = ws.ch[1].ptr<uint8_t>(y);
    const uint8_t* Vv = V.ptr<uint8_t>(y);
    const float* T = ws.thr_s.ptr<float>(y);
    uint8_t* M = ws.mask.ptr<uint8_t>(y);
    for (int x = 0; x < V.cols; ++x) {
      const float v = Vv[x] / 255.0f;
      M[x] =
          (H[x] >= r.h0 && H[x] <= r.h1 && S[x] >= r.s0 && S[x] <= r.s1 && v >= T[x] && v >= float(p.v_min)) ? 255 : 0;
    }
  }
}

// Beyond the paper: bright unsaturated pixels join the blue mask where they connect to it.
void grow_pale(const HsvSegmentParams& p, const HsvRange& r, HsvWorkspace& ws) {
  const cv::Mat& V = ws.ch[2];
  cv::Mat dummy;
  const double v_otsu = cv::threshold(V, dummy, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU) / 255.0;
  ws.pale.create(V.size(), CV_8U);
  for (int y = 0; y < V.rows; ++y) {
    const uint8_t* S = ws.ch[1].ptr<uint8_t>(y);
    const uint8_t* Vv = V.ptr<uint8_t>(y);
    const float* T = ws.thr_s.ptr<float>(y);
    const uint8_t* M = ws.mask.ptr<uint8_t>(y);
    uint8_t* P = ws.pale.ptr<uint8_t>(y);
    for (int x = 0; x < V.cols; ++x) {
      const float v = Vv[x] / 255.0f;
      P[x] = (M[x] || (S[x] < r.s0 && v >= T[x] && v >= float(v_otsu) && v >= float(p.v_min))) ? 255 : 0;
    }
  }
  // Keep the parts of (blue ∪ pale) that contain blue.
  const int n = cv::connectedComponents(ws.pale, ws.labels, 8, CV_32S);
  std::vector<uint8_t> seeded(size_t(n), 0);
  for (int y = 0; y < V.rows; ++y) {
    const int32_t* L = ws.labels.ptr<int32_t>(y);
    const uint8_t* M = ws.mask.ptr<uint8_t>(y);
    for (int x = 0; x < V.cols; ++x)
      if (M[x]) seeded[size_t(L[x])] = 1;
  }
  for (int y = 0; y < V.rows; ++y) {
    const int32_t* L = ws.labels.ptr<int32_t>(y);
    uint8_t* M = ws.mask.ptr<uint8_t>(y);
    for (int x = 0; x < V.cols; ++x) M[x] = (L[x] > 0 && seeded[size_t(L[x])]) ? 255 : 0;
  }
}

}  // namespace

cv::Mat segment_hsv(const cv::Mat& bgr8, const HsvSegmentParams& p, HsvWorkspace& ws) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3) throw Error("segment_hsv: expected an 8-bit 3-channel image");
  cv::cvtColor(bgr8, ws.hsv, cv::COLOR_BGR2HSV);  // H in [0, 180), S and V in [0, 255]
  cv::split(ws.hsv, ws.ch);
  v_threshold(ws.ch[2], p, ws);
  const HsvRange range = hsv_range(p);
  blue_mask(p, range, ws);
  if (p.grow_pale) grow_pale(p, range, ws);
  if (p.close_size > 1) {
    cv::morphologyEx(ws.mask, ws.mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {p.close_size, p.close_size}));
  }
  return ws.mask;
}

cv::Mat segment_hsv(const cv::Mat& bgr8, const HsvSegmentParams& params) {
  HsvWorkspace ws;
  return segment_hsv(bgr8, params, ws).clone();
}

}  // namespace horizon::hsv
