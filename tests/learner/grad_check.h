#pragma once
// Central-difference gradient checks for the network tests.
#include <cmath>
#include <functional>
#include <vector>

namespace evolve::nn::testing {

// Relative error ||num - analytic|| / (||num|| + ||analytic||) of d loss / d v[i] over
// the indices `which` (all of [0, n) when empty).
inline double GradError(const std::function<double()>& loss, float* v, int n, const float* analytic,
                        float eps = 1e-2f, const std::vector<int>& which = {}) {
  double num_sq = 0, ana_sq = 0, diff_sq = 0;
  const int count = which.empty() ? n : static_cast<int>(which.size());
  for (int k = 0; k < count; ++k) {
    const int i = which.empty() ? k : which[k];
    const float keep = v[i];
    v[i] = keep + eps;
    const double up = loss();
    v[i] = keep - eps;
    const double down = loss();
    v[i] = keep;
    const double num = (up - down) / (2 * eps);
    num_sq += num * num;
    ana_sq += double(analytic[i]) * analytic[i];
    diff_sq += (num - analytic[i]) * (num - analytic[i]);
  }
  return std::sqrt(diff_sq) / (std::sqrt(num_sq) + std::sqrt(ana_sq) + 1e-12);
}

}  // namespace evolve::nn::testing
