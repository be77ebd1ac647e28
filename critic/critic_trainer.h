#pragma once
/// @file
/// CriticTrainer: fits the ProgressCritic to demonstrations only. A pair (i, j) of frames
/// of one demonstration with time-progress p = t / (T - 1) gets the label
/// c = 100 (p_j - p_i) / (1 - p_i), clipped to [-100, 100] (DESIGN.md section 5.3);
/// reversed pairs (j < i) teach regression and equal frames teach zero. With this label the
/// accumulation of ProgressEstimator recovers p exactly for a perfect critic. Mean squared
/// error on c / 100, Adam, random-shift augmentation, batch split over threads.
///
/// Two more sources of pairs make the critic harder to fool (issue 16 section 3), each a
/// fraction of every batch: labelled failure rollouts (critic/labelled_rollout.h; a pair
/// of their frames gets the label of its two per-frame progress values, so a stall teaches
/// zero and a drop teaches regression), and mismatched pairs (two frames of a
/// demonstration under another task's instruction: no progress, label 0). With neither
/// given the trainer draws exactly the pairs it drew before they existed.

#include <cstdint>
#include <functional>

#include "critic/labelled_rollout.h"
#include "critic/progress_critic.h"
#include "learner/sft_dataset.h"

namespace evolve {

/// The label of a pair at time-progress p_i, p_j in [0, 1].
double ProgressLabel(double p_i, double p_j);

struct CriticTrainOptions {
  int steps = 4000;
  int batch = 64;
  float lr = 1e-3f;
  int max_shift = 4;
  int threads = 2;
  double reversed_fraction = 0.3;
  double equal_fraction = 0.1;
  /// Share of pairs drawn from the failure rollouts (when there are any), in [0, 1).
  double failure_fraction = 0.3;
  /// Share of pairs that are demonstration frames under another instruction, in [0, 1).
  double mismatch_fraction = 0.0;
  uint64_t seed = 0;
};

class CriticTrainer {
 public:
  /// `failures` (optional, may be empty) must hold frames of the critic's input size and
  /// outlive the trainer. Throws std::invalid_argument on a size or fraction out of range.
  CriticTrainer(const ProgressCritic& critic, const SftDataset& data, CriticTrainOptions options,
                const std::vector<LabelledRollout>* failures = nullptr);
  /// Returns the mean loss (MSE of c / 100) of the last 50 steps.
  float Train(nn::Vec* params, const std::function<void(int, float)>& progress);
  double samples_per_second() const { return samples_per_second_; }

 private:
  const ProgressCritic& critic_;
  const SftDataset& data_;
  CriticTrainOptions options_;
  const std::vector<LabelledRollout>* failures_;
  std::vector<std::vector<int>> failure_tokens_;
  double samples_per_second_ = 0;
};

}  // namespace evolve
