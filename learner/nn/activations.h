#pragma once
/// @file
/// Element-wise activations (no parameters).

#include "learner/nn/tensor.h"

namespace evolve::nn {

/// ReLU: y = max(0, x); backward dx = dy where y > 0.
struct Relu {
  static void Forward(const Mat& x, Mat* y) { *y = x.cwiseMax(0.0f); }
  static void Backward(const Mat& y, const Mat& dy, Mat* dx) {
    *dx = (y.array() > 0.0f).select(dy, 0.0f);
  }
};

}  // namespace evolve::nn
