#include "track/gaussian.hpp"

#include "horizon/angles.hpp"

#include <cmath>

namespace horizon::track {

std::vector<double> GaussianWindow::coefficients(int window, double sigma) {
  std::vector<double> c(static_cast<size_t>(window));
  double s = 0;
  for (int k = 0; k < window; ++k) s += c[size_t(window - 1 - k)] = std::exp(-0.5 * (k / sigma) * (k / sigma));
  for (auto& v : c) v /= s;
  return c;
}

GaussianWindow::GaussianWindow(int window, double sigma, bool wraps) : k_(window), wraps_(wraps) {
  for (int k = 0; k < window; ++k) w_.push_back(std::exp(-0.5 * (k / sigma) * (k / sigma)));
}

void GaussianWindow::push(double z) {
  z_.push_back(z);
  if (int(z_.size()) > k_) z_.pop_front();
}

double GaussianWindow::value_deg() const {
  const double newest = z_.back();
  double s = 0, ws = 0;
  for (size_t lag = 0; lag < z_.size(); ++lag) {
    double z = z_[z_.size() - 1 - lag];
    if (wraps_) z = newest + wrap_deg_180(z - newest);  // average on the unwrapped circle
    s += w_[lag] * z;
    ws += w_[lag];
  }
  const double v = s / ws;
  return wraps_ ? wrap_deg_180(v) : v;
}

}  // namespace horizon::track
