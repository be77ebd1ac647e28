#pragma once
/// @file
/// DemoAnchor: behaviour cloning on the SFT demonstrations, added to every GRPO step of a
/// test-time-training run (issue 16 section 4; InstructGPT's "PPO-ptx" mixes the
/// pretraining loss into the RL loss the same way). GRPO moves the sampled policy; where a
/// task's argmax succeeds far more often than its samples (long task 2: 50% against about
/// 12% sampled at T 0.5), even a perfect reward moves the argmax away from what works. The
/// anchor's cross-entropy on the demonstrated states is near zero at the SFT start (it was
/// trained there) and pulls back only what the run moved, on those states alone.
///
/// The frames of step k are drawn from (seed, k) alone, so a resumed run draws what the
/// uninterrupted one would have. Holds its dataset; read-only after construction except
/// for its workspace, so one anchor per thread.

#include <atomic>
#include <cstdint>
#include <string>

#include "learner/demo_frames.h"
#include "learner/vla_policy.h"

namespace evolve {

class DemoAnchor {
 public:
  /// Takes `data` (at the policy's image size, at least one frame); `policy` must outlive
  /// the anchor. Throws std::invalid_argument for weight <= 0, batch < 1, no frames, an image
  /// size not the policy's, or a target outside [0, kBins).
  DemoAnchor(const VlaPolicy& policy, DemoFrames data, double weight, int batch, uint64_t seed);

  /// Adds weight * d(CE)/d(params) of step `step`'s batch to `grads` (num_params floats)
  /// and returns weight * CE, the mean over the batch's tokens (the SFT's loss: targets
  /// smoothed over 2 bins, temperature 1, no augmentation).
  double AddGradient(const float* params, int64_t step, float* grads);

  double weight() const { return weight_; }
  /// Calls of AddGradient so far, and the sum of the losses they returned (safe to read
  /// from another thread while AddGradient runs).
  int64_t calls() const { return calls_.load(); }
  double loss_sum() const { return loss_sum_.load(); }
  int batch() const { return batch_; }
  const DemoFrames& data() const { return data_; }

 private:
  const VlaPolicy& policy_;
  DemoFrames data_;
  double weight_;
  int batch_;
  uint64_t seed_;
  std::atomic<int64_t> calls_{0};
  std::atomic<double> loss_sum_{0};
  VlaPolicy::Workspace ws_;
  VlaPolicy::Batch obs_;
};

}  // namespace evolve
