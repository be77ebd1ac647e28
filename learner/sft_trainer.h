#pragma once
/// @file
/// SftTrainer: supervised finetuning of the VLA policy by cross-entropy on the discretised
/// demonstration actions, with random-shift image augmentation, Adam and gradient
/// clipping. Each step's batch is split over worker threads, each with its own workspace
/// and gradient buffer; the gradients are summed before the update, so the result does not
/// depend on the thread count beyond floating-point summation order. Targets may be
/// smoothed over neighbouring bins and the result may be a moving average of the iterates.

#include <cstdint>
#include <functional>

#include "learner/nn/adam.h"
#include "learner/sft_dataset.h"
#include "learner/vla_policy.h"

namespace evolve {

struct SftOptions {
  int steps = 2000;
  int batch = 64;
  float lr = 1e-3f;
  int max_shift = 4;   ///< augmentation: random translation in pixels
  int threads = 2;
  uint64_t seed = 0;
  float smooth_bins = 2;  ///< Gaussian target smoothing, in bins (0: one-hot targets)
  /// Decay of an exponential moving average of the parameters, returned instead of the
  /// last iterate (0: off). Early on the decay is min(ema, (1 + step) / (10 + step)).
  float ema = 0.999f;
};

class SftTrainer {
 public:
  /// Throws std::invalid_argument when the dataset's image size is not the policy's or ema
  /// is outside [0, 1).
  SftTrainer(const VlaPolicy& policy, const SftDataset& data, SftOptions options);
  /// Runs the optimisation on `params` (initialised by the caller). `progress(step, loss)`
  /// is called after every step. Returns the mean loss of the last 50 steps.
  float Train(nn::Vec* params, const std::function<void(int, float)>& progress);
  /// Samples per second of the last Train().
  double samples_per_second() const { return samples_per_second_; }

 private:
  const VlaPolicy& policy_;
  const SftDataset& data_;
  SftOptions options_;
  double samples_per_second_ = 0;
};

}  // namespace evolve
