// Gaussian-weighted filter (seed 000, IV-C): the last K measurements weighted by
// exp(−0.5 (k/σ)²), k = 0 for the newest, normalised over the measurements present.
#pragma once

#include <deque>
#include <vector>

namespace horizon::track {

class GaussianWindow {
 public:
  GaussianWindow(int window, double sigma, bool wraps);
  void push(double z_deg);
  void clear() { z_.clear(); }
  bool empty() const { return z_.empty(); }
  double value_deg() const;
  // Normalised coefficients, oldest first.
  static std::vector<double> coefficients(int window, double sigma);

 private:
  int k_;
  bool wraps_;
  std::vector<double> w_;  // by lag: w_[0] = newest
  std::deque<double> z_;   // newest at the back
};

}  // namespace horizon::track
