#include "polar/sun_vector.hpp"

#include "horizon/angles.hpp"
#include "horizon/attitude.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace horizon::polar {

void SunVectorParams::validate() const {
  if (!(min_dop >= 0 && min_dop < 1)) throw Error("heading: min_dop must be in [0, 1)");
  if (blocks_x < 2 || blocks_y < 2 || blocks_x * blocks_y > 64)
    throw Error("heading: the jackknife grid must be at least 2 x 2 and at most 64 blocks");
  if (reweightings < 0 || reweightings > 10) throw Error("heading: reweightings must be in [0, 10]");
  if (!(cauchy_scale > 0)) throw Error("heading: cauchy_scale must be > 0");
  if (pixel_step < 1 || pixel_step > 16) throw Error("heading: pixel_step must be in [1, 16]");
}

namespace {

// Camera → level frame (heading 0): seed 001 eq. 22 and its transfer matrix.
cv::Matx33d camera_to_level(const CameraModel& cam, const Attitude& level) {
  return rot_y(level.pitch_deg * kRadPerDeg) * rot_x(level.roll_deg * kRadPerDeg) * cam.R_body_cam;
}

// Step 1: every used pixel's E-vector, its derivative along the AoP and its ray, in camera axes.
void gather_pixels(const StokesImage& st, const CameraModel& cam, const SunVectorParams& p, std::vector<SkyPixel>& px) {
  const cv::Matx33d Kinv = cam.K().inv();
  const int W = st.valid.cols, H = st.valid.rows;
  const float var_qu = float(st.qu_noise * st.qu_noise), min_dop = float(p.min_dop);
  const float k0x = float(Kinv(0, 0)), k0y = float(Kinv(1, 0)), k0z = float(Kinv(2, 0));
  px.clear();
  const int step = p.pixel_step;
  for (int y = 0; y < H; y += step) {
    const uint8_t* ok = st.valid.ptr<uint8_t>(y);
    const float *Q = st.Q.ptr<float>(y), *U = st.U.ptr<float>(y), *D = st.dop.ptr<float>(y);
    const int by = y * p.blocks_y / H;
    const cv::Vec3d row = Kinv * cv::Vec3d(0, y, 1);  // the ray of (x, y) is row + x · Kinv's first column
    for (int x = 0; x < W; x += step) {
      if (!ok[x] || D[x] < min_dop) continue;
      const float q = Q[x], u = U[x], n2 = q * q + u * u;
      if (!(n2 > 0)) continue;
      // (cos A, sin A) from (cos 2A, sin 2A) = (Q, U)/n by the half-angle formulas (e's sign is free).
      const float c2 = q / std::sqrt(n2), ca = std::sqrt(std::max(0.f, 0.5f * (1 + c2))),
                  sa = std::copysign(std::sqrt(std::max(0.f, 0.5f * (1 - c2))), u);
      const float rx = float(row[0]) + x * k0x, ry = float(row[1]) + x * k0y, rz = float(row[2]) + x * k0z;
      // e ⟂ r with its projection at angle A, and its derivative in A.
      const float ez = -(ca * rx + sa * ry) / rz, dz_raw = (sa * rx - ca * ry) / rz;
      const float inv_len = 1 / std::sqrt(1 + ez * ez);
      const float ex = ca * inv_len, ey = sa * inv_len, ezn = ez * inv_len;
      const float proj = -sa * ex + ca * ey + dz_raw * ezn;
      const float inv_r = 1 / std::sqrt(rx * rx + ry * ry + rz * rz);
      px.push_back({ex, ey, ezn, (-sa - proj * ex) * inv_len, (ca - proj * ey) * inv_len,
                    (dz_raw - proj * ezn) * inv_len, rx * inv_r, ry * inv_r, rz * inv_r, n2, var_qu / (4 * n2), D[x],
                    by * p.blocks_x + x * p.blocks_x / W});
    }
  }
}

// The weight of a pixel for the sun at s (camera axes): (Q² + U²)/sin²γ, times the Cauchy factor
// of its residual in units of its σ, over 1/inv_scale; or the base weight Q² + U² (inv_scale ≤ 0:
// the first pass).
inline float weight(const SkyPixel& q, const cv::Vec3f& s, float inv_scale) {
  if (inv_scale <= 0) return q.w;
  const float cg = s[0] * q.rx + s[1] * q.ry + s[2] * q.rz, sin2 = std::max(0.01f, 1 - cg * cg);
  const float base = q.w / sin2, z = (s[0] * q.ex + s[1] * q.ey + s[2] * q.ez) * std::sqrt(base) * inv_scale;
  return base / (1 + z * z);
}

// Step 2: the scatter Σ w (e eᵀ − var A · d dᵀ) per block, summed in camera axes and turned into
// the level frame by M; returns the total and the sum of the weights. Pixels are in row order, so
// a block's pixels come in runs, each summed in floats and then added in doubles.
cv::Matx33d accumulate(const std::vector<SkyPixel>& px, const cv::Vec3f& s_cam, float inv_scale, const cv::Matx33d& M,
                       int blocks, std::vector<cv::Matx33d>& block_scatter, double& sum_w) {
  std::array<std::array<double, 7>, 64> acc{};
  for (size_t i = 0; i < px.size();) {
    const int block = px[i].block;
    float a0 = 0, a1 = 0, a2 = 0, a3 = 0, a4 = 0, a5 = 0, sw = 0;
    for (; i < px.size() && px[i].block == block; ++i) {
      const SkyPixel& q = px[i];
      const float w = weight(q, s_cam, inv_scale), wc = w * q.c;
      a0 += w * q.ex * q.ex - wc * q.dx * q.dx;
      a1 += w * q.ex * q.ey - wc * q.dx * q.dy;
      a2 += w * q.ex * q.ez - wc * q.dx * q.dz;
      a3 += w * q.ey * q.ey - wc * q.dy * q.dy;
      a4 += w * q.ey * q.ez - wc * q.dy * q.dz;
      a5 += w * q.ez * q.ez - wc * q.dz * q.dz;
      sw += w;
    }
    std::array<double, 7>& a = acc[size_t(block)];
    a[0] += a0, a[1] += a1, a[2] += a2, a[3] += a3, a[4] += a4, a[5] += a5, a[6] += sw;
  }
  block_scatter.resize(size_t(blocks));
  cv::Matx33d total = cv::Matx33d::zeros();
  sum_w = 0;
  for (int k = 0; k < blocks; ++k) {
    const std::array<double, 7>& a = acc[size_t(k)];
    const cv::Matx33d S_cam(a[0], a[1], a[2], a[1], a[3], a[4], a[2], a[4], a[5]);
    block_scatter[size_t(k)] = M * S_cam * M.t();
    total += block_scatter[size_t(k)];
    sum_w += a[6];
  }
  return total;
}

// The Cauchy factor's scale: cauchy_scale × the robust σ (1.4826 · median) of the residuals in
// units of their own σ, from a sample of the pixels.
float robust_scale(const std::vector<SkyPixel>& px, const cv::Vec3f& s, double cauchy_scale,
                   std::vector<float>& sample) {
  sample.clear();
  const size_t stride = std::max<size_t>(1, px.size() / 4000);
  for (size_t i = 0; i < px.size(); i += stride) {
    const SkyPixel& q = px[i];
    const float cg = s[0] * q.rx + s[1] * q.ry + s[2] * q.rz, sin2 = std::max(0.01f, 1 - cg * cg);
    sample.push_back(std::fabs((s[0] * q.ex + s[1] * q.ey + s[2] * q.ez) * std::sqrt(q.w / sin2)));
  }
  auto mid = sample.begin() + long(sample.size() / 2);
  std::nth_element(sample.begin(), mid, sample.end());
  return std::max(1e-12f, float(cauchy_scale * 1.4826) * *mid);
}

cv::Vec3d on_cone(double phi, double el_rad) {
  return {std::cos(el_rad) * std::cos(phi), std::cos(el_rad) * std::sin(phi), -std::sin(el_rad)};
}
double cone_cost(const cv::Matx33d& S, double phi, double el_rad) {
  const cv::Vec3d s = on_cone(phi, el_rad);
  return s.dot(S * s);
}

// Golden-section search of the cone cost on [a, b].
double refine_on_cone(const cv::Matx33d& S, double el, double a, double b) {
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - g * (b - a), d = a + g * (b - a), fc = cone_cost(S, c, el), fd = cone_cost(S, d, el);
  for (int it = 0; it < 60 && b - a > 1e-7; ++it) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - g * (b - a), fc = cone_cost(S, c, el);
    } else {
      a = c, c = d, fc = fd, d = a + g * (b - a), fd = cone_cost(S, d, el);
    }
  }
  return 0.5 * (a + b);
}

// Step 3: the local minima of the cost on the sun's cone (φ, rad), lowest first (at most two).
std::array<double, 2> cone_minima(const cv::Matx33d& S, double el, int& found) {
  constexpr int kScan = 72;
  std::array<double, kScan> f{};
  for (int i = 0; i < kScan; ++i) f[size_t(i)] = cone_cost(S, 2 * kPi * i / kScan, el);
  std::array<std::pair<double, double>, 2> best{{{1e300, 0}, {1e300, 0}}};
  found = 0;
  const double step = 2 * kPi / kScan;
  for (int i = 0; i < kScan; ++i) {
    const double fi = f[size_t(i)];
    if (fi > f[size_t((i + kScan - 1) % kScan)] || fi > f[size_t((i + 1) % kScan)]) continue;
    const double phi = refine_on_cone(S, el, (i - 1) * step, (i + 1) * step);
    const std::pair<double, double> m{cone_cost(S, phi, el), phi};
    if (m < best[0]) {
      best[1] = best[0];
      best[0] = m;
    } else if (m < best[1]) {
      best[1] = m;
    }
    ++found;
  }
  found = std::min(found, 2);
  return {best[0].second, best[1].second};
}

// The Rayleigh DoP pattern's misfit for the sun at s (camera axes) over a sample of the pixels:
// the best δmax, then the mean square.
double dop_misfit(const std::vector<SkyPixel>& px, const cv::Vec3d& s) {
  double sxy = 0, sxx = 0, syy = 0;
  int n = 0;
  const size_t stride = std::max<size_t>(1, px.size() / 4000);
  for (size_t i = 0; i < px.size(); i += stride) {
    const double cg = s[0] * px[i].rx + s[1] * px[i].ry + s[2] * px[i].rz, m = (1 - cg * cg) / (1 + cg * cg);
    sxy += m * px[i].dop;
    sxx += m * m;
    syy += double(px[i].dop) * px[i].dop;
    ++n;
  }
  return sxx > 0 ? (syy - sxy * sxy / sxx) / n : 1.0;
}

// Of the cone's minima, the sun's: the lower cost, unless a second minimum about 180° away is
// within reach, when the DoP pattern votes too (the AoP alone cannot tell ψ from ψ + 180° for a
// sun on the horizon).
double choose_phi(const cv::Matx33d& S, double sum_w, double el, const std::vector<SkyPixel>& px,
                  const cv::Matx33d& M) {
  int found = 0;
  const std::array<double, 2> m = cone_minima(S, el, found);
  if (found < 2 || std::fabs(std::remainder(m[1] - m[0], 2 * kPi)) < 150 * kRadPerDeg) return m[0];
  auto score = [&](double phi) {
    return cone_cost(S, phi, el) / sum_w + 0.5 * dop_misfit(px, M.t() * on_cone(phi, el));
  };
  return score(m[1]) < score(m[0]) ? m[1] : m[0];
}

double heading_of(double phi, const SunPosition& sun) {
  return std::fmod(std::fmod(sun.azimuth_deg - phi * kDegPerRad, 360.0) + 360.0, 360.0);
}

// Step 5: the delete-one-block jackknife of the heading, each refit started at φ.
double jackknife_sigma_deg(const cv::Matx33d& S, const std::vector<cv::Matx33d>& blocks, double phi, double el,
                           int& used) {
  std::vector<double> phis;
  for (const auto& B : blocks) {
    if (B(0, 0) + B(1, 1) + B(2, 2) <= 0) continue;
    const double p = refine_on_cone(S - B, el, phi - 0.5, phi + 0.5);
    phis.push_back(std::remainder(p - phi, 2 * kPi));
  }
  used = int(phis.size());
  if (used < 2) return 180;
  double mean = 0, var = 0;
  for (double d : phis) mean += d / used;
  for (double d : phis) var += (d - mean) * (d - mean);
  return std::sqrt(double(used - 1) / used * var) * kDegPerRad;
}

}  // namespace

void fit_sun_vector(const StokesImage& st, const CameraModel& cam, const Attitude& level, const SunPosition& sun,
                    const SunVectorParams& p, SunVectorWorkspace& ws, SunVectorFit& out) {
  p.validate();
  out = SunVectorFit{};
  const cv::Matx33d M = camera_to_level(cam, level);
  gather_pixels(st, cam, p, ws.px);
  if (ws.px.size() < 10) return;
  const int blocks = p.blocks_x * p.blocks_y;
  const double el = sun.elevation_deg * kRadPerDeg;
  double sum_w = 0, phi = 0;
  cv::Matx33d S = accumulate(ws.px, cv::Vec3f(0, 0, 0), 0, M, blocks, ws.block_scatter, sum_w);
  for (int pass = 0;; ++pass) {
    phi = choose_phi(S, sum_w, el, ws.px, M);
    if (pass == p.reweightings) break;
    const cv::Vec3f s_cam(M.t() * on_cone(phi, el));
    const float scale = robust_scale(ws.px, s_cam, p.cauchy_scale, ws.sample);
    S = accumulate(ws.px, s_cam, 1 / scale, M, blocks, ws.block_scatter, sum_w);
  }
  out.heading_deg = heading_of(phi, sun);
  out.heading_sigma_deg = jackknife_sigma_deg(S, ws.block_scatter, phi, el, out.blocks);
  // Uncompensated: the E-vectors turned from the level frame to the camera's (R = M_flat·Mᵀ), so
  // their scatter is R S Rᵀ.
  const cv::Matx33d R = camera_to_level(cam, Attitude{0, 0}) * M.t();
  int found = 0;
  out.uncompensated_heading_deg = heading_of(cone_minima(R * S * R.t(), el, found)[0], sun);
  // The free eigenvector (smallest eigenvalue), turned toward the sky.
  cv::Matx31d values;
  cv::Matx33d vectors;
  cv::eigen(S, values, vectors);
  cv::Vec3d s_free(vectors(2, 0), vectors(2, 1), vectors(2, 2));
  if (s_free[2] > 0) s_free = -s_free;
  out.free_elevation_deg = std::asin(std::clamp(-s_free[2], -1.0, 1.0)) * kDegPerRad;
  // Residual and DoP over the pixels, with their base weights.
  const cv::Vec3d s = M.t() * on_cone(phi, el);
  double r2 = 0, sw = 0, dsum = 0;
  for (const SkyPixel& q : ws.px) {
    const double d = s[0] * q.ex + s[1] * q.ey + s[2] * q.ez;
    r2 += q.w * d * d;
    sw += q.w;
    dsum += q.dop;
  }
  out.residual_deg = std::asin(std::min(1.0, std::sqrt(r2 / sw))) * kDegPerRad;
  out.dop = dsum / double(ws.px.size());
  out.pixels = int(ws.px.size());
  out.valid = std::isfinite(out.heading_deg) && std::isfinite(out.heading_sigma_deg);
}

}  // namespace horizon::polar
