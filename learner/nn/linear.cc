#include "learner/nn/linear.h"

#include <algorithm>
#include <cmath>

#include "learner/nn/check.h"

namespace evolve::nn {

Linear::Linear(ParameterLayout* layout, const std::string& name, int in, int out) : in_(in), out_(out) {
  w_ = layout->Add(name + ".weight", in * out);
  b_ = layout->Add(name + ".bias", out);
}

void Linear::Init(float* params, std::mt19937_64& rng, float gain) const {
  const float bound = gain * std::sqrt(6.0f / in_);
  std::uniform_real_distribution<float> u(-bound, bound);
  for (int i = 0; i < in_ * out_; ++i) params[w_ + i] = u(rng);
  for (int i = 0; i < out_; ++i) params[b_ + i] = 0.0f;
}

void Linear::Forward(const float* params, const Mat& x, Mat* y) const {
  CheckShape("Linear::Forward", "x", x, -1, in_);
  ConstMatMap W(params + w_, out_, in_);
  ConstVecMap b(params + b_, out_);
  y->noalias() = x * W.transpose();
  y->rowwise() += b.transpose();
}

// At n = 1 (and in + out + 1 >= 20, below which Eigen multiplies coefficient by coefficient),
// Forward's product is Eigen's row-major matrix-vector kernel (y^T = W x^T, alpha
// 1, into zeros); the bias is added after. That kernel reduces each output row on its own,
// the same way wherever the row sits in a block of 8, 4, 2 or 1 (the scheme by which it walks
// the rows), so calling the same kernel on a slice of W whose start is a multiple of 8 and
// whose end is a multiple of 8 or W's end reproduces every row's bits. Slices outside,
// batch rows inside: each slice (kAsAloneBlock x in floats) stays in L1 across the batch,
// and W is read from memory once per call instead of once per row.
void Linear::ForwardAsAlone(const float* params, const Mat& x, Mat* y) const {
  static_assert(kAsAloneBlock % 8 == 0, "a block must start and end on Eigen's 8-row boundaries");
  CheckShape("Linear::ForwardAsAlone", "x", x, -1, in_);
  using Index = Eigen::Index;
  if (x.rows() == 1) return Forward(params, x, y);
  if (in_ + 1 + out_ < EIGEN_GEMM_TO_COEFFBASED_THRESHOLD) {
    // So small that Eigen's batch-1 product is its coefficient-wise one, not the kernel: row by row.
    y->resize(x.rows(), out_);
    Mat row, alone;
    for (Index i = 0; i < x.rows(); ++i) {
      row = x.row(i);
      Forward(params, row, &alone);
      y->row(i) = alone;
    }
    return;
  }
  using LhsMapper = Eigen::internal::const_blas_data_mapper<float, Index, Eigen::RowMajor>;
  using RhsMapper = Eigen::internal::const_blas_data_mapper<float, Index, Eigen::ColMajor>;
  using Gemv = Eigen::internal::general_matrix_vector_product<Index, float, LhsMapper, Eigen::RowMajor, false, float,
                                                              RhsMapper, false>;
  y->setZero(x.rows(), out_);
  const float* W = params + w_;
  for (int s = 0; s < out_; s += kAsAloneBlock) {
    const int len = std::min(kAsAloneBlock, out_ - s);
    const LhsMapper lhs(W + static_cast<size_t>(s) * in_, in_);
    for (Index i = 0; i < x.rows(); ++i) {
      Gemv::run(len, in_, lhs, RhsMapper(x.data() + i * x.cols(), 1), y->data() + i * y->cols() + s, 1, 1.0f);
    }
  }
  ConstVecMap b(params + b_, out_);
  y->rowwise() += b.transpose();
}

void Linear::Backward(const float* params, const Mat& x, const Mat& dy, Mat* dx, float* grads) const {
  CheckShape("Linear::Backward", "x", x, -1, in_);
  CheckShape("Linear::Backward", "dy", dy, x.rows(), out_);
  ConstMatMap W(params + w_, out_, in_);
  MatMap dW(grads + w_, out_, in_);
  VecMap db(grads + b_, out_);
  dW.noalias() += dy.transpose() * x;
  db += dy.colwise().sum().transpose();
  if (dx) dx->noalias() = dy * W;
}

}  // namespace evolve::nn
