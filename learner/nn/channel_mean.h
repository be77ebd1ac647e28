#pragma once
/// @file
/// ChannelMean (global average pooling): per channel, the mean of its h*w activations.
/// (n, c*h*w) CHW rows -> (n, c). Beside a spatial softmax, which reports only where a
/// feature is, it reports how strongly the feature is present (a stove that is on, an object
/// that is gone). No parameters; safe to share across threads.

#include "learner/nn/tensor.h"

namespace evolve::nn {

class ChannelMean {
 public:
  ChannelMean(int channels, int h, int w) : c_(channels), hw_(h * w) {}
  void Forward(const Mat& x, Mat* y) const;
  /// dx (n, c*h*w) = dy / (h*w) broadcast over each channel's positions; overwrites *dx.
  void Backward(const Mat& dy, Mat* dx) const;
  /// Adds that gradient into *dx (already sized (n, c*h*w)).
  void AddBackward(const Mat& dy, Mat* dx) const;
  int out_size() const { return c_; }

 private:
  int c_, hw_;
};

}  // namespace evolve::nn
