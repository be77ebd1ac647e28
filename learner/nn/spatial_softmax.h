#pragma once
/// @file
/// Spatial softmax (Levine et al.): per channel, a softmax over the h*w positions, and the
/// expected image coordinates (x, y) in [-1, 1] under it. (n, c*h*w) -> (n, 2c), laid out
/// x_0, y_0, x_1, y_1, ... No parameters.

#include "learner/nn/tensor.h"

namespace evolve::nn {

class SpatialSoftmax {
 public:
  SpatialSoftmax(int channels, int h, int w) : c_(channels), h_(h), w_(w) {}
  void Forward(const Mat& x, Mat* y) const;
  void Backward(const Mat& x, const Mat& dy, Mat* dx) const;
  int out_size() const { return 2 * c_; }

 private:
  float Px(int ix) const { return w_ > 1 ? -1.0f + 2.0f * ix / (w_ - 1) : 0.0f; }
  float Py(int iy) const { return h_ > 1 ? -1.0f + 2.0f * iy / (h_ - 1) : 0.0f; }
  int c_, h_, w_;
};

}  // namespace evolve::nn
