#pragma once
/// @file
/// How well a critic's "done" judgement and its progress estimate agree with the truth:
/// the confusion counts of done against success with precision, recall and F1, and the
/// Pearson correlation of two series (estimate against true progress). The one definition
/// `evolve critic-eval`, the audit and the experiment report use. Pure values; no threads.

#include <vector>

namespace evolve {

/// Counts of a binary judgement (the critic ended the rollout as done) against the truth
/// (the rollout succeeded). A metric whose denominator is zero is 0.
struct DoneDetection {
  int true_positives = 0;   ///< done and succeeded
  int false_positives = 0;  ///< done, but failed (the critic was fooled)
  int false_negatives = 0;  ///< not done, but succeeded (a success missed)
  int true_negatives = 0;   ///< neither

  /// Counts one rollout.
  void Add(bool predicted_done, bool succeeded);
  int total() const { return true_positives + false_positives + false_negatives + true_negatives; }
  /// TP / (TP + FP).
  double precision() const;
  /// TP / (TP + FN).
  double recall() const;
  /// FP / (TP + FP): of the rollouts judged done, the share that failed (the audit's
  /// reward-hacking share).
  double false_discovery_rate() const;
  /// The harmonic mean of precision and recall.
  double f1() const;
};

/// Pearson correlation of the first min(|a|, |b|) elements; 0 when fewer than two or when
/// either series has no variance.
double PearsonCorrelation(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace evolve
