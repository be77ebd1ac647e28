#include "learner/nn/spatial_softmax.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "learner/nn/check.h"

namespace evolve::nn {

void SpatialSoftmax::Forward(const Mat& x, Mat* y) const {
  CheckShape("SpatialSoftmax::Forward", "x", x, -1, static_cast<long>(c_) * h_ * w_);
  const int hw = h_ * w_;
  y->resize(x.rows(), 2 * c_);
  std::vector<float> p(hw);
  for (int i = 0; i < x.rows(); ++i)
    for (int c = 0; c < c_; ++c) {
      const float* in = x.data() + i * x.cols() + c * hw;
      const float mx = *std::max_element(in, in + hw);
      float z = 0;
      for (int j = 0; j < hw; ++j) z += (p[j] = std::exp(in[j] - mx));
      float ex = 0, ey = 0;
      for (int j = 0; j < hw; ++j) {
        ex += p[j] / z * Px(j % w_);
        ey += p[j] / z * Py(j / w_);
      }
      (*y)(i, 2 * c) = ex;
      (*y)(i, 2 * c + 1) = ey;
    }
}

void SpatialSoftmax::Backward(const Mat& x, const Mat& dy, Mat* dx) const {
  CheckShape("SpatialSoftmax::Backward", "x", x, -1, static_cast<long>(c_) * h_ * w_);
  CheckShape("SpatialSoftmax::Backward", "dy", dy, x.rows(), 2 * c_);
  const int hw = h_ * w_;
  dx->resize(x.rows(), x.cols());
  std::vector<float> p(hw);
  for (int i = 0; i < x.rows(); ++i)
    for (int c = 0; c < c_; ++c) {
      const float* in = x.data() + i * x.cols() + c * hw;
      float* out = dx->data() + i * dx->cols() + c * hw;
      const float mx = *std::max_element(in, in + hw);
      float z = 0;
      for (int j = 0; j < hw; ++j) z += (p[j] = std::exp(in[j] - mx));
      float ex = 0, ey = 0;
      for (int j = 0; j < hw; ++j) {
        p[j] /= z;
        ex += p[j] * Px(j % w_);
        ey += p[j] * Py(j / w_);
      }
      const float gx = dy(i, 2 * c), gy = dy(i, 2 * c + 1);
      for (int j = 0; j < hw; ++j) out[j] = p[j] * (gx * (Px(j % w_) - ex) + gy * (Py(j / w_) - ey));
    }
}

}  // namespace evolve::nn
