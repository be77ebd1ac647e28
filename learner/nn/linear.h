#pragma once
/// @file
/// Linear: y = x W^T + b, x of shape (n, in), W (out, in) row-major, b (out).
///
/// Two forward passes. Forward is the training one: one matrix product for the batch, whose
/// rounding depends on the batch size (Eigen picks a vector kernel at n = 1 and a blocked
/// GEMM above). ForwardAsAlone gives every row the bits Forward gives it in a batch of one
/// (the actors' forward), while reading W once for the whole batch: what an actor stepping
/// several environments with one forward needs for results that do not depend on how many
/// it steps. Stateless and const: any number of threads may call both at once.

#include <cstdint>
#include <random>

#include "learner/nn/tensor.h"

namespace evolve::nn {

class Linear {
 public:
  Linear(ParameterLayout* layout, const std::string& name, int in, int out);
  /// He-uniform weights scaled by `gain`, zero bias.
  void Init(float* params, std::mt19937_64& rng, float gain = 1.0f) const;
  void Forward(const float* params, const Mat& x, Mat* y) const;
  /// y.row(i) is, to the bit, what Forward gives for x.row(i) alone, for every i; W is
  /// streamed once per call in blocks of kAsAloneBlock output rows reused across the batch.
  void ForwardAsAlone(const float* params, const Mat& x, Mat* y) const;
  /// Output rows per block of ForwardAsAlone: a multiple of 8 (Eigen's vector kernel works
  /// through 8 rows at a time, so a block boundary never changes how a row is reduced).
  static constexpr int kAsAloneBlock = 32;
  /// Accumulates dW, db into `grads`; writes dx when `dx` is not null.
  void Backward(const float* params, const Mat& x, const Mat& dy, Mat* dx, float* grads) const;
  int in() const { return in_; }
  int out() const { return out_; }
  int weight_offset() const { return w_; }
  /// Multiply-adds of one sample's forward pass, counted as 2 FLOPs each.
  int64_t flops() const { return 2LL * in_ * out_; }

 private:
  int in_, out_, w_, b_;
};

}  // namespace evolve::nn
