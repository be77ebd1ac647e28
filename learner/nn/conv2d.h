#pragma once
/// @file
/// Conv2d. Input (n, cin*h*w) in CHW order, output (n, cout*ho*wo) with ho = (h + 2 pad -
/// k) / stride + 1. Weights (cout, cin*k*k). The forward pass convolves directly from a
/// zero-padded, column-phase-split copy of each sample (no patch matrix, no GEMM packing),
/// three groups of eight output columns by four channels at a time, each output summed from
/// zero over its taps in (c, ky, kx) order with one multiply-add each (a multiply and an add
/// at a level without FMA). On the encoder's layers at x86-64-v3 that is the order of Eigen's
/// GEMM kernel over the patch matrix, so the result is that of im2col + GEMM to the bit
/// (tested; ForwardByGemm is that reference); Eigen's order differs on other shapes and
/// levels. The backward pass is im2col and GEMMs. Layers hold shapes only; the forward's
/// scratch buffers are thread_local, so threads may share a layer.

#include <cstdint>
#include <random>

#include "learner/nn/tensor.h"

namespace evolve::nn {

class Conv2d {
 public:
  Conv2d(ParameterLayout* layout, const std::string& name, int cin, int cout, int h, int w, int k,
         int stride, int pad);
  void Init(float* params, std::mt19937_64& rng) const;
  void Forward(const float* params, const Mat& x, Mat* y) const;
  /// Forward through im2col and one Eigen GEMM per sample: the reference Forward matches to
  /// the bit on the encoder's layers at x86-64-v3 (public for its tests).
  void ForwardByGemm(const float* params, const Mat& x, Mat* y) const;
  void Backward(const float* params, const Mat& x, const Mat& dy, Mat* dx, float* grads) const;
  int out_h() const { return ho_; }
  int out_w() const { return wo_; }
  int cout() const { return cout_; }
  int out_size() const { return cout_ * ho_ * wo_; }
  int in_size() const { return cin_ * h_ * w_; }
  /// Multiply-adds of one sample's forward pass, counted as 2 FLOPs each.
  int64_t flops() const { return 2LL * cout_ * cin_ * k_ * k_ * ho_ * wo_; }

  /// The patch matrix of one sample x (cin h w floats, CHW): cols (cin k k, ho wo), row
  /// (c k + ky) k + kx holding, for every output pixel, the input under that tap (0 in the
  /// padding). Forward multiplies it by the weights. Public for its tests.
  void Im2Col(const float* x, Mat* cols) const;

 private:
  /// Im2Col when every stride phase of a row is exactly as wide as the output (wo == ceil(w
  /// / stride): the policy's and the critic's layers): one copy per tap. False otherwise.
  bool Im2ColByPlanes(const float* x, Mat* cols) const;
  void ValidColumns(int kx, int* lo, int* hi) const;
  void Col2ImAdd(const Mat& cols, float* dx) const;
  int cin_, cout_, h_, w_, k_, stride_, pad_, ho_, wo_, w_off_, b_off_;
};

}  // namespace evolve::nn
