#include "critic/critic_ensemble.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace evolve {

EnsembleRule EnsembleRule::FromName(const std::string& name, double k) {
  if (!(k >= 0)) throw std::invalid_argument("ensemble k must be >= 0, got " + std::to_string(k));
  EnsembleRule r;
  r.k = k;
  if (name == "min") {
    r.kind = Kind::kMin;
  } else if (name == "mean") {
    r.kind = Kind::kMean;
  } else if (name == "mean-std") {
    r.kind = Kind::kMeanMinusStd;
  } else {
    throw std::invalid_argument("unknown ensemble rule '" + name + "' (accepted: min, mean, mean-std)");
  }
  return r;
}

std::string EnsembleRule::name() const {
  switch (kind) {
    case Kind::kMin: return "min";
    case Kind::kMean: return "mean";
    case Kind::kMeanMinusStd: return "mean-std";
  }
  return "?";
}

double EnsembleRule::Combine(const std::vector<double>& values) const {
  if (values.empty()) throw std::invalid_argument("an ensemble needs at least one answer, got none");
  const double lo = *std::min_element(values.begin(), values.end());
  if (kind == Kind::kMin) return lo;
  double mean = 0;
  for (double v : values) mean += v;
  mean /= values.size();
  if (kind == Kind::kMean) return mean;
  double var = 0;
  for (double v : values) var += (v - mean) * (v - mean);
  const double sd = std::sqrt(var / values.size());
  return std::max(lo, mean - k * sd);
}

}  // namespace evolve
