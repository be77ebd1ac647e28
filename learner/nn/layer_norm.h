#pragma once
/// @file
/// LayerNorm over the features of each row: y = (x - mean) / sqrt(var + eps) * gamma + beta.

#include "learner/nn/tensor.h"

namespace evolve::nn {

class LayerNorm {
 public:
  LayerNorm(ParameterLayout* layout, const std::string& name, int features, float eps = 1e-5f);
  /// gamma = 1, beta = 0.
  void Init(float* params) const;
  void Forward(const float* params, const Mat& x, Mat* y) const;
  void Backward(const float* params, const Mat& x, const Mat& dy, Mat* dx, float* grads) const;
  int features() const { return n_; }

 private:
  int n_, g_, b_;
  float eps_;
};

}  // namespace evolve::nn
