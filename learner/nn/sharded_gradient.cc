#include "learner/nn/sharded_gradient.h"

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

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
  std::vector<std::exception_ptr> errors(T);
  auto work = [&](int t) {
    try {
      grads_[t].setZero();
      losses_[t] = shard(t, ShardBegin(batch, t), ShardSize(batch, t), grads_[t].data());
    } catch (...) {
      errors[t] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < T; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  total_.setZero();
  for (int t = 0; t < T; ++t) total_ += grads_[t];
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
