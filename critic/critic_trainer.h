#pragma once
/// @file
/// CriticTrainer: fits the ProgressCritic to demonstrations only. A pair (i, j) of frames
/// of one demonstration with time-progress p = t / (T - 1) gets the label
/// c = 100 (p_j - p_i) / (1 - p_i), clipped to [-100, 100] (DESIGN.md section 5.3);
/// reversed pairs (j < i) teach regression and equal frames teach zero. With this label the
/// accumulation of ProgressEstimator recovers p exactly for a perfect critic. Mean squared
/// error on c / 100, Adam, random-shift augmentation, batch split over threads.

#include <cstdint>
#include <functional>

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
  uint64_t seed = 0;
};

class CriticTrainer {
 public:
  CriticTrainer(const ProgressCritic& critic, const SftDataset& data, CriticTrainOptions options);
  /// Returns the mean loss (MSE of c / 100) of the last 50 steps.
  float Train(nn::Vec* params, const std::function<void(int, float)>& progress);
  double samples_per_second() const { return samples_per_second_; }

 private:
  const ProgressCritic& critic_;
  const SftDataset& data_;
  CriticTrainOptions options_;
  double samples_per_second_ = 0;
};

}  // namespace evolve
