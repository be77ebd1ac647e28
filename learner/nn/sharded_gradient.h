#pragma once
/// @file
/// ShardedGradient: one data-parallel gradient step over a batch, the one used by the SFT
/// and the critic trainers. A batch of B samples is split into T contiguous shards,
/// shard t holding samples [B*t/T, B*(t+1)/T); each shard's gradient is computed on a
/// thread of its own (shard 0 on the caller's) into a buffer of its own, and the buffers
/// are then summed in shard order (the sum itself spread over the T threads by element
/// ranges, which does not change a bit of it), so for a given T the sum, and every weight trained
/// from it, is the same to the bit on every run. The buffers are allocated once, at
/// construction. Compute() is called from one thread at a time; the shard function must
/// touch only its shard's state (its workspace, its batch) besides what it only reads.

#include <functional>
#include <vector>

#include "learner/nn/tensor.h"

namespace evolve::nn {

class ShardedGradient {
 public:
  /// One shard's work: the gradient of its `n` samples starting at `lo`, added into `grad`
  /// (num_params floats, zeroed before the call), already scaled for the whole batch's
  /// mean; returns the shard's own mean loss.
  using ShardFn = std::function<float(int shard, int lo, int n, float* grad)>;

  /// `threads` >= 1 shards (values below 1 count as 1); `num_params` >= 0 floats each.
  ShardedGradient(int threads, int num_params);

  /// Runs every shard of a batch of `batch` >= 1 samples and sums their gradients into
  /// total(). Returns the shards' losses weighted by their share of the batch. An exception
  /// thrown by a shard is rethrown here, after every thread has joined.
  float Compute(int batch, const ShardFn& shard);
  /// As Compute, for shards whose losses are already weighted parts of the whole: returns
  /// their plain sum, in shard order.
  double ComputeSummed(int batch, const ShardFn& shard);

  /// The summed gradient of the last Compute() (num_params floats).
  Vec* total() { return &total_; }
  int threads() const { return static_cast<int>(grads_.size()); }
  /// Shard t's first sample and sample count in a batch of `batch`.
  int ShardBegin(int batch, int t) const { return batch * t / threads(); }
  int ShardSize(int batch, int t) const { return ShardBegin(batch, t + 1) - ShardBegin(batch, t); }

 private:
  /// Runs the shards and sums their gradients into total_; the losses stay in losses_.
  void Run(int batch, const ShardFn& shard);
  std::vector<Vec> grads_;
  std::vector<float> losses_;
  Vec total_;
};

}  // namespace evolve::nn
