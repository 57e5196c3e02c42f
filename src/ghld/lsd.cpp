#include "ghld/lsd.hpp"

#include "horizon/types.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace horizon::ghld {

void LsdParams::validate() const {
  auto fail = [](const std::string& m) { throw Error("LSD parameters: " + m); };
  if (!(scale > 0 && scale <= 1)) fail("scale must be in (0, 1]");
  if (!(sigma_scale > 0)) fail("sigma_scale must be > 0");
  if (!(quant >= 0)) fail("quant must be >= 0");
  if (!(ang_th_deg > 0 && ang_th_deg < 180)) fail("ang_th_deg must be in (0, 180)");
  if (!(density_th >= 0 && density_th < 1)) fail("density_th must be in [0, 1)");
  if (n_bins < 1) fail("n_bins must be >= 1");
}

namespace {

constexpr float kNotDef = -1024.f;  // the reference code's NOTDEF angle
constexpr double kPi = 3.14159265358979323846;

// std::round for the non-negative grey levels here (half away from zero), inlined: libm's roundf
// is a call per pixel.
inline float round_nonnegative(float v) { return float(int(v + 0.5f)); }

// Step 1: Gaussian anti-aliasing (σ = sigma_scale / scale, kernel 1 + 2·⌈σ·√(2·3·ln 10)⌉ taps, the
// reference code's 10⁻³ tail) of the 8-bit image, then bilinear resampling by `scale` with pixel
// centres aligned, each result rounded to 8 bits — what OpenCV's LSD does (GaussianBlur, then
// resize INTER_LINEAR_EXACT), so segments agree with the detector GHLD was built on. (The reference
// code's gaussian_sampler samples the kernel at the fractional position instead; its effective
// blur is smaller and, on binary sky masks, breaks a staircase edge into shorter segments.)
// The Gaussian taps of σ into ws.kernel, normalised; returns the half-width h (n = 2h + 1 taps).
int gaussian_kernel(double sigma, LsdWorkspace& ws) {
  const int h = int(std::ceil(sigma * std::sqrt(2 * 3.0 * std::log(10.0))));
  const int n = 1 + 2 * h;
  ws.kernel.resize(size_t(n));
  double ksum = 0;
  for (int i = 0; i < n; ++i) {
    const double v = (i - h) / sigma;
    ksum += (ws.kernel[size_t(i)] = float(std::exp(-0.5 * v * v)));
  }
  for (auto& k : ws.kernel) k = float(k / ksum);
  return h;
}

int reflect101(int j, int size) {
  if (size == 1) return 0;
  while (j < 0 || j >= size) j = j < 0 ? -j : 2 * size - 2 - j;
  return j;
}

// Row pass of the blur into `rows` (X·Y). Each output is the taps' sum in tap order (as a
// per-pixel loop would add them), but accumulated tap by tap over the whole row: the additions
// of neighbouring pixels are independent, so the inner loop vectorises instead of waiting on one
// running sum.
void blur_rows(const cv::Mat& in, int h, LsdWorkspace& ws, float* rows) {
  const int X = in.cols, Y = in.rows, n = 2 * h + 1;
  ws.row_in.resize(size_t(X));
  float* r = ws.row_in.data();
  const int x_lo = std::min(h, X), x_hi = std::max(x_lo, X - h);  // [x_lo, x_hi): no reflection
  for (int y = 0; y < Y; ++y) {
    const uint8_t* in_row = in.ptr<uint8_t>(y);
    for (int x = 0; x < X; ++x) r[x] = float(in_row[x]);
    float* o = rows + size_t(y) * size_t(X);
    for (int x = x_lo; x < x_hi; ++x) o[x] = 0.f;
    for (int i = 0; i < n; ++i) {
      const float k = ws.kernel[size_t(i)];
      const float* src = r + (i - h);
      for (int x = x_lo; x < x_hi; ++x) o[x] += k * src[x];
    }
    auto border = [&](int x) {
      float sum = 0;
      for (int i = 0; i < n; ++i) sum += ws.kernel[size_t(i)] * r[reflect101(x + i - h, X)];
      o[x] = sum;
    };
    for (int x = 0; x < x_lo; ++x) border(x);
    for (int x = x_hi; x < X; ++x) border(x);
  }
}

// Column pass of the blur from `rows` into `blurred`, rounded to 8-bit values.
void blur_columns(int X, int Y, int h, const LsdWorkspace& ws, const float* rows, float* blurred) {
  const int n = 2 * h + 1;
  for (int y = 0; y < Y; ++y) {
    float* o = blurred + size_t(y) * size_t(X);
    std::fill(o, o + X, 0.f);
    for (int i = 0; i < n; ++i) {
      const float k = ws.kernel[size_t(i)];
      const float* src = rows + size_t(reflect101(y + i - h, Y)) * size_t(X);
      for (int x = 0; x < X; ++x) o[x] += k * src[x];
    }
    for (int x = 0; x < X; ++x) o[x] = std::min(255.f, round_nonnegative(o[x]));
  }
}

// Where output index i reads the input, pixel centres aligned: (i + ½)/s − ½, clamped.
void resample_source(int i, int size_in, double s, int& i0, float& f) {
  const double v = (i + 0.5) / s - 0.5;
  i0 = int(std::floor(v));
  f = float(v - i0);
  if (i0 < 0) {
    i0 = 0;
    f = 0;
  }
  if (i0 >= size_in - 1) {
    i0 = size_in - 1;
    f = 0;
  }
}

// Bilinear resampling of the X × Y `blurred` image into ws.scaled (W × H), 8-bit results.
void resample_bilinear(int X, int Y, int W, int H, double scale, const float* blurred, LsdWorkspace& ws) {
  ws.scaled.resize(size_t(W) * size_t(H));
  ws.col_x0.resize(size_t(W));
  ws.col_fx.resize(size_t(W));
  for (int x = 0; x < W; ++x) resample_source(x, X, scale, ws.col_x0[size_t(x)], ws.col_fx[size_t(x)]);
  for (int y = 0; y < H; ++y) {
    int y0;
    float fy;
    resample_source(y, Y, scale, y0, fy);
    const float* r0 = blurred + size_t(y0) * size_t(X);
    const float* r1 = blurred + size_t(std::min(y0 + 1, Y - 1)) * size_t(X);
    float* o = ws.scaled.data() + size_t(y) * size_t(W);
    for (int x = 0; x < W; ++x) {
      const int x0 = ws.col_x0[size_t(x)];
      const float fx = ws.col_fx[size_t(x)];
      const int x1 = std::min(x0 + 1, X - 1);
      const float v = (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
      o[x] = round_nonnegative(v);
    }
  }
}

void gaussian_sampler(const cv::Mat& in, double scale, double sigma_scale, LsdWorkspace& ws, int& W, int& H) {
  const int X = in.cols, Y = in.rows;
  W = std::max(1, int(std::lround(X * scale)));
  H = std::max(1, int(std::lround(Y * scale)));
  const double sigma = scale < 1 ? sigma_scale / scale : sigma_scale;
  const int h = gaussian_kernel(sigma, ws);
  // Blur at the input size: rows into tmp, columns into blurred (reusing `scaled` as its buffer
  // would alias the output, so tmp holds both passes: [0, X·Y) rows, [X·Y, 2·X·Y) columns).
  ws.tmp.resize(2 * size_t(X) * size_t(Y));
  float* rows = ws.tmp.data();
  float* blurred = rows + size_t(X) * size_t(Y);
  blur_rows(in, h, ws, rows);
  blur_columns(X, Y, h, ws, rows, blurred);
  resample_bilinear(X, Y, W, H, scale, blurred, ws);
}

// Step 2: gradient norm and level-line angle from the 2×2 neighbourhood; the pseudo-ordering.
void ll_angle(int W, int H, double threshold, int n_bins, LsdWorkspace& ws) {
  const size_t N = size_t(W) * size_t(H);
  ws.angle.assign(N, kNotDef);  // the last row and column stay NOTDEF
  ws.modgrad.assign(N, 0.f);
  const float* img = ws.scaled.data();
  float max_grad = -1;
  size_t n_defined = 0;
  for (int y = 0; y + 1 < H; ++y)
    for (int x = 0; x + 1 < W; ++x) {
      const size_t a = size_t(y) * size_t(W) + size_t(x);
      const float com1 = img[a + size_t(W) + 1] - img[a];  // D − A
      const float com2 = img[a + 1] - img[a + size_t(W)];  // B − C
      const float gx = com1 + com2, gy = com1 - com2;
      const float norm = std::sqrt((gx * gx + gy * gy) / 4.f);
      ws.modgrad[a] = norm;
      if (norm > threshold) {
        ws.angle[a] = std::atan2(gx, -gy);
        max_grad = std::max(max_grad, norm);
        ++n_defined;
      }
    }
  // Counting sort of the defined pixels by norm bin, strongest first, raster order within a bin
  // (NOTDEF pixels never seed a region, so they are left out).
  const double bin_coef = max_grad > 0 ? double(n_bins - 1) / max_grad : 0;
  ws.bin_count.assign(size_t(n_bins) + 1, 0);
  auto bin_of = [&](size_t a) { return n_bins - 1 - std::min(n_bins - 1, int(ws.modgrad[a] * bin_coef)); };
  for (size_t a = 0; a < N; ++a)
    if (ws.angle[a] != kNotDef) ++ws.bin_count[size_t(bin_of(a)) + 1];
  for (int b = 0; b < n_bins; ++b) ws.bin_count[size_t(b) + 1] += ws.bin_count[size_t(b)];
  ws.ordered.resize(n_defined);
  for (size_t a = 0; a < N; ++a)
    if (ws.angle[a] != kNotDef) ws.ordered[ws.bin_count[size_t(bin_of(a))]++] = int(a);
}

inline bool is_aligned(const LsdWorkspace& ws, int W, int H, int x, int y, double theta, double prec) {
  if (x < 0 || y < 0 || x >= W || y >= H) return false;
  const float a = ws.angle[size_t(y) * size_t(W) + size_t(x)];
  if (a == kNotDef) return false;
  double d = std::fabs(theta - a);  // both in [−π, π]
  if (d > 1.5 * kPi) d = std::fabs(d - 2 * kPi);
  return d <= prec;
}

double angle_diff_signed(double a, double b) {
  double d = a - b;
  while (d <= -kPi) d += 2 * kPi;
  while (d > kPi) d -= 2 * kPi;
  return d;
}

// Step 3: grow a region of aligned pixels from seed (x, y); returns its mean level-line angle.
double region_grow(int sx, int sy, double prec, int W, int H, LsdWorkspace& ws) {
  auto& reg = ws.region;
  reg.clear();
  const size_t s = size_t(sy) * size_t(W) + size_t(sx);
  double reg_angle = ws.angle[s];
  reg.push_back({sx, sy, ws.angle[s], ws.modgrad[s]});
  ws.used[s] = 1;
  double sum_dx = std::cos(reg_angle), sum_dy = std::sin(reg_angle);
  for (size_t i = 0; i < reg.size(); ++i) {
    const int px = reg[i].x, py = reg[i].y;
    for (int yy = std::max(py - 1, 0); yy <= std::min(py + 1, H - 1); ++yy)
      for (int xx = std::max(px - 1, 0); xx <= std::min(px + 1, W - 1); ++xx) {
        const size_t a = size_t(yy) * size_t(W) + size_t(xx);
        if (ws.used[a] || !is_aligned(ws, W, H, xx, yy, reg_angle, prec)) continue;
        ws.used[a] = 1;
        reg.push_back({xx, yy, ws.angle[a], ws.modgrad[a]});
        sum_dx += std::cos(double(ws.angle[a]));
        sum_dy += std::sin(double(ws.angle[a]));
        reg_angle = std::atan2(sum_dy, sum_dx);
      }
  }
  return reg_angle;
}

struct Rect {
  double x1, y1, x2, y2, width;
};

// Step 4: the rectangle of the region (false when the region has no extent to orient).
bool region2rect(const std::vector<LsdWorkspace::RegionPoint>& reg, double reg_angle, double prec, Rect& rec) {
  double x = 0, y = 0, sum = 0;
  for (auto& q : reg) {
    x += q.x * double(q.modgrad);
    y += q.y * double(q.modgrad);
    sum += q.modgrad;
  }
  if (!(sum > 0)) return false;
  x /= sum;
  y /= sum;
  // Principal axis of the weighted inertia matrix: the eigenvector of its smallest eigenvalue.
  double ixx = 0, iyy = 0, ixy = 0;
  for (auto& q : reg) {
    const double dx = q.x - x, dy = q.y - y, w = q.modgrad;
    ixx += dy * dy * w;
    iyy += dx * dx * w;
    ixy -= dx * dy * w;
  }
  if (std::fabs(ixx) + std::fabs(iyy) + std::fabs(ixy) <= 1e-12) return false;
  const double lambda = 0.5 * (ixx + iyy - std::sqrt((ixx - iyy) * (ixx - iyy) + 4.0 * ixy * ixy));
  double theta = std::fabs(ixx) > std::fabs(iyy) ? std::atan2(lambda - ixx, ixy) : std::atan2(ixy, lambda - iyy);
  if (std::fabs(angle_diff_signed(theta, reg_angle)) > prec) theta += kPi;  // along the level lines
  const double dx = std::cos(theta), dy = std::sin(theta);
  double l_min = 0, l_max = 0, w_min = 0, w_max = 0;
  for (auto& q : reg) {
    const double rx = q.x - x, ry = q.y - y;
    const double l = rx * dx + ry * dy, w = -rx * dy + ry * dx;
    l_max = std::max(l_max, l);
    l_min = std::min(l_min, l);
    w_max = std::max(w_max, w);
    w_min = std::min(w_min, w);
  }
  rec = {x + l_min * dx, y + l_min * dy, x + l_max * dx, y + l_max * dy, std::max(1.0, w_max - w_min)};
  return true;
}

double density_of(const std::vector<LsdWorkspace::RegionPoint>& reg, const Rect& r) {
  return double(reg.size()) / (std::hypot(r.x1 - r.x2, r.y1 - r.y2) * r.width);
}

// Step 5b: drop the points farthest from the seed (radius × 0.75 each round) until dense enough.
bool reduce_region_radius(double reg_angle, double prec, double density, double density_th, int W, LsdWorkspace& ws,
                          Rect& rec) {
  auto& reg = ws.region;
  const double xc = reg[0].x, yc = reg[0].y;
  double rad_sq = std::max((xc - rec.x1) * (xc - rec.x1) + (yc - rec.y1) * (yc - rec.y1),
                           (xc - rec.x2) * (xc - rec.x2) + (yc - rec.y2) * (yc - rec.y2));
  while (density < density_th) {
    rad_sq *= 0.75 * 0.75;
    for (size_t i = 0; i < reg.size(); ++i) {
      const double dx = reg[i].x - xc, dy = reg[i].y - yc;
      if (dx * dx + dy * dy > rad_sq) {
        ws.used[size_t(reg[i].y) * size_t(W) + size_t(reg[i].x)] = 0;
        std::swap(reg[i], reg.back());
        reg.pop_back();
        --i;
      }
    }
    if (reg.size() < 2) return false;
    if (!region2rect(reg, reg_angle, prec, rec)) return false;
    density = density_of(reg, rec);
  }
  return true;
}

// Step 5: LSD_REFINE_STD's refinement of a region whose rectangle is not dense enough.
bool refine(double reg_angle, double prec, double density_th, int W, int H, LsdWorkspace& ws, Rect& rec) {
  auto& reg = ws.region;
  double density = density_of(reg, rec);
  if (density >= density_th) return true;
  // A tighter tolerance: twice the standard deviation of the angles near the seed.
  const int sx = reg[0].x, sy = reg[0].y;
  const double ang_c = reg[0].angle;
  double sum = 0, s_sum = 0;
  int n = 0;
  for (auto& q : reg) {
    ws.used[size_t(q.y) * size_t(W) + size_t(q.x)] = 0;
    if (std::hypot(double(q.x - sx), double(q.y - sy)) < rec.width) {
      const double d = angle_diff_signed(q.angle, ang_c);
      sum += d;
      s_sum += d * d;
      ++n;
    }
  }
  const double mean = sum / n;
  const double tau = 2.0 * std::sqrt(std::max(0.0, (s_sum - 2.0 * mean * sum) / n + mean * mean));
  reg_angle = region_grow(sx, sy, tau, W, H, ws);
  if (reg.size() < 2) return false;
  if (!region2rect(reg, reg_angle, prec, rec)) return false;
  density = density_of(reg, rec);
  if (density < density_th) return reduce_region_radius(reg_angle, prec, density, density_th, W, ws, rec);
  return true;
}

}  // namespace

void lsd_detect(const cv::Mat& gray8, const LsdParams& p, LsdWorkspace& ws, std::vector<cv::Vec4f>& lines) {
  if (gray8.empty() || gray8.type() != CV_8UC1) throw Error("lsd_detect: expected a non-empty 8-bit grey image");
  lines.clear();
  const double prec = kPi * p.ang_th_deg / 180;  // τ in radians
  const double prob = p.ang_th_deg / 180;        // p: probability of an aligned point
  const double rho = p.quant / std::sin(prec);   // gradient norm threshold
  int W = gray8.cols, H = gray8.rows;
  if (p.scale != 1) {
    gaussian_sampler(gray8, p.scale, p.sigma_scale, ws, W, H);
  } else {
    ws.scaled.resize(size_t(W) * size_t(H));
    for (int y = 0; y < H; ++y) {
      const uint8_t* r = gray8.ptr<uint8_t>(y);
      std::copy(r, r + W, ws.scaled.begin() + std::ptrdiff_t(y) * W);
    }
  }
  if (W < 2 || H < 2) return;
  ll_angle(W, H, rho, p.n_bins, ws);
  const double log_nt = 5 * (std::log10(double(W)) + std::log10(double(H))) / 2 + std::log10(11.0);
  const size_t min_reg_size = size_t(-log_nt / std::log10(prob));  // smallest meaningful region
  ws.used.assign(size_t(W) * size_t(H), 0);
  for (int a : ws.ordered) {
    if (ws.used[size_t(a)]) continue;
    const int sx = a % W, sy = a / W;
    const double reg_angle = region_grow(sx, sy, prec, W, H, ws);
    if (ws.region.size() < min_reg_size) continue;
    Rect rec;
    if (!region2rect(ws.region, reg_angle, prec, rec)) continue;
    if (!refine(reg_angle, prec, p.density_th, W, H, ws, rec)) continue;
    // Gradient samples sit at pixel corners (the 2×2 mask): half a pixel, then back to the input.
    const double s = p.scale;
    lines.emplace_back(float((rec.x1 + 0.5) / s), float((rec.y1 + 0.5) / s), float((rec.x2 + 0.5) / s),
                       float((rec.y2 + 0.5) / s));
  }
}

}  // namespace horizon::ghld
