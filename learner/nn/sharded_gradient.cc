#include "learner/nn/sharded_gradient.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "learner/nn/parallel_chunks.h"

namespace evolve::nn {

ShardedGradient::ShardedGradient(int threads, int num_params)
    : grads_(std::max(1, threads), Vec::Zero(std::max(0, num_params))),
      losses_(grads_.size()),
      total_(Vec::Zero(std::max(0, num_params))) {
  if (num_params < 0) throw std::invalid_argument("num_params must be >= 0, got " + std::to_string(num_params));
}

void ShardedGradient::Run(int batch, const ShardFn& shard) {
  if (batch < 1) throw std::invalid_argument("batch must be >= 1, got " + std::to_string(batch));
  const int T = threads();
  RunOnThreads(T, [&](int t) {
    grads_[t].setZero();
    losses_[t] = shard(t, ShardBegin(batch, t), ShardSize(batch, t), grads_[t].data());
  });
  // The shards' sum, element by element in shard order as a whole-vector sum would be,
  // spread over the threads (parallel_chunks.h: the same bits).
  ParallelChunks(total_.size(), T, [&](int64_t lo, int64_t n) {
    AlignedVecMap total(total_.data() + lo, n);
    total.setZero();
    for (int t = 0; t < T; ++t) total += AlignedVecMap(grads_[t].data() + lo, n);
  });
}

float ShardedGradient::Compute(int batch, const ShardFn& shard) {
  Run(batch, shard);
  float loss = 0;  // each shard's mean loss, weighted by its share of the batch
  for (int t = 0; t < threads(); ++t) loss += losses_[t] * ShardSize(batch, t) / static_cast<float>(batch);
  return loss;
}

double ShardedGradient::ComputeSummed(int batch, const ShardFn& shard) {
  Run(batch, shard);
  double loss = 0;
  for (int t = 0; t < threads(); ++t) loss += losses_[t];
  return loss;
}

}  // namespace evolve::nn
