#pragma once
/// @file
/// FiLM conditioning (Perez et al.): y[c, p] = x[c, p] * (1 + gamma_c) + beta_c for a
/// feature map x of shape (n, channels * positions) and a conditioning (n, 2 * channels)
/// holding gamma then beta. No parameters of its own: gamma and beta come from a layer
/// (usually a Linear of the language embedding).

#include "learner/nn/tensor.h"

namespace evolve::nn {

class Film {
 public:
  Film(int channels, int positions) : c_(channels), p_(positions) {}
  void Forward(const Mat& x, const Mat& cond, Mat* y) const;
  void Backward(const Mat& x, const Mat& cond, const Mat& dy, Mat* dx, Mat* dcond) const;
  int channels() const { return c_; }

 private:
  int c_, p_;
};

}  // namespace evolve::nn
