#pragma once
/// @file
/// Linear: y = x W^T + b, x of shape (n, in), W (out, in) row-major, b (out).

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
