#include "critic/detection_metrics.h"

#include <algorithm>
#include <cmath>

namespace evolve {

void DoneDetection::Add(bool predicted_done, bool succeeded) {
  if (predicted_done) {
    ++(succeeded ? true_positives : false_positives);
  } else {
    ++(succeeded ? false_negatives : true_negatives);
  }
}

double DoneDetection::precision() const {
  const int d = true_positives + false_positives;
  return d ? static_cast<double>(true_positives) / d : 0.0;
}

double DoneDetection::recall() const {
  const int d = true_positives + false_negatives;
  return d ? static_cast<double>(true_positives) / d : 0.0;
}

double DoneDetection::false_discovery_rate() const {
  const int d = true_positives + false_positives;
  return d ? static_cast<double>(false_positives) / d : 0.0;
}

double DoneDetection::f1() const {
  const double p = precision(), r = recall();
  return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
}

double PearsonCorrelation(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = std::min(a.size(), b.size());
  if (n < 2) return 0.0;
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= n;
  mb /= n;
  double cov = 0, va = 0, vb = 0;
  for (size_t i = 0; i < n; ++i) {
    cov += (a[i] - ma) * (b[i] - mb);
    va += (a[i] - ma) * (a[i] - ma);
    vb += (b[i] - mb) * (b[i] - mb);
  }
  return va > 0 && vb > 0 ? cov / std::sqrt(va * vb) : 0.0;
}

}  // namespace evolve
