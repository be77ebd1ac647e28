#include "critic/predicate_progress.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace evolve {

std::vector<float> PredicateProgressLabels(const std::vector<float>& f) {
  const size_t n = f.size();
  for (size_t t = 0; t < n; ++t) {
    if (!(f[t] >= 0.0f && f[t] <= 1.0f)) {
      throw std::invalid_argument("predicate progress: frame " + std::to_string(t) + " has goal fraction " +
                                  std::to_string(f[t]) + ", must be in [0, 1]");
    }
  }
  std::vector<float> g(n), labels(n);
  if (n == 0) return labels;
  for (size_t t = 0; t < n; ++t) {
    g[t] = f[t] >= 1.0f ? 1.0f : f[0] >= 1.0f ? 0.0f : std::max(0.0f, (f[t] - f[0]) / (1.0f - f[0]));
  }
  // Frames where the high-water mark rises, with the mark reached there (frame 0: its g).
  std::vector<size_t> at = {0};
  std::vector<float> mark = {g[0]};
  for (size_t t = 1; t < n; ++t) {
    if (g[t] > mark.back()) {
      at.push_back(t);
      mark.push_back(g[t]);
    }
  }
  size_t e = 0;  // the last rise at or before t
  for (size_t t = 0; t < n; ++t) {
    while (e + 1 < at.size() && at[e + 1] <= t) ++e;
    float label = mark[e];
    if (e + 1 < at.size()) {
      const float w = static_cast<float>(t - at[e]) / static_cast<float>(at[e + 1] - at[e]);
      label = mark[e] + (mark[e + 1] - mark[e]) * w;
    }
    labels[t] = g[t] < mark[e] ? g[t] : label;
  }
  return labels;
}

}  // namespace evolve
