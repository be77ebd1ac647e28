#pragma once
/// @file
/// Progressive horizon extension (DESIGN.md section 5.5): stage s caps rollouts at
/// H_s = round(fraction_s * max_steps), advancing after a fixed number of iterations per
/// stage; with it off every rollout may run to the full horizon. Plain value type.

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace evolve {

struct HorizonSchedule {
  std::vector<double> fractions = {0.4, 0.7, 1.0};
  int iterations_per_stage = 4;
  bool enabled = true;

  /// Stage of `iteration` (from 0); the last stage lasts for ever.
  int Stage(int iteration) const {
    if (!enabled) return static_cast<int>(fractions.size()) - 1;
    return std::min(static_cast<int>(fractions.size()) - 1, iteration / std::max(1, iterations_per_stage));
  }
  /// H_max at `iteration` for a suite of `max_steps`, rounded to whole 8-step chunks.
  int Horizon(int iteration, int max_steps) const {
    const double f = fractions.at(Stage(iteration));
    const int h = static_cast<int>(std::lround(f * max_steps / 8.0)) * 8;
    return std::max(8, std::min(h, max_steps));
  }
  /// Throws std::invalid_argument unless the fractions increase strictly to 1.
  void Validate() const {
    if (fractions.empty() || std::abs(fractions.back() - 1.0) > 1e-9)
      throw std::invalid_argument("horizon fractions must end at 1.0");
    for (size_t i = 0; i < fractions.size(); ++i)
      if (fractions[i] <= 0 || (i > 0 && fractions[i] <= fractions[i - 1]))
        throw std::invalid_argument("horizon fractions must increase strictly, got " + std::to_string(fractions[i]));
  }
};

}  // namespace evolve
