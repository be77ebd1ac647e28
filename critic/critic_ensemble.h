#pragma once
/// @file
/// A conservative ensemble of progress critics (issue 16 §3): several critics answer the
/// same frame pair and one rule makes their answers one, so that a state that fools one
/// critic but not the others is not rewarded as finished. The rules follow RLinf's STEAM
/// progress estimation (the minimum over critics) and the usual lower confidence bound (the
/// mean less k standard deviations). Answers are the critic's c in [-100, 100]; every rule
/// returns a value in the range of its inputs. Pure values; no threads, no state.

#include <string>
#include <vector>

namespace evolve {

/// How the members' answers become one.
struct EnsembleRule {
  enum class Kind { kMean, kMin, kMeanMinusStd };
  Kind kind = Kind::kMin;
  double k = 1.0;  ///< kMeanMinusStd: standard deviations subtracted, >= 0

  /// "min", "mean" or "mean-std" (with `k`); throws std::invalid_argument naming the
  /// accepted names, or for k < 0.
  static EnsembleRule FromName(const std::string& name, double k = 1.0);
  std::string name() const;

  /// The combined answer of `values` (one per critic, at least one; throws
  /// std::invalid_argument for none). kMeanMinusStd uses the population standard
  /// deviation and is clamped to the smallest member's answer from below.
  double Combine(const std::vector<double>& values) const;
};

}  // namespace evolve
