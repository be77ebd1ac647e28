#include "learner/nn/layer_norm.h"

#include <cmath>

#include "learner/nn/check.h"

namespace evolve::nn {

LayerNorm::LayerNorm(ParameterLayout* layout, const std::string& name, int features, float eps)
    : n_(features), eps_(eps) {
  g_ = layout->Add(name + ".gamma", features);
  b_ = layout->Add(name + ".beta", features);
}

void LayerNorm::Init(float* params) const {
  for (int i = 0; i < n_; ++i) {
    params[g_ + i] = 1.0f;
    params[b_ + i] = 0.0f;
  }
}

void LayerNorm::Forward(const float* params, const Mat& x, Mat* y) const {
  CheckShape("LayerNorm::Forward", "x", x, -1, n_);
  ConstVecMap g(params + g_, n_), b(params + b_, n_);
  y->resize(x.rows(), n_);
  for (int i = 0; i < x.rows(); ++i) {
    const float mean = x.row(i).mean();
    const float var = (x.row(i).array() - mean).square().mean();
    const float inv = 1.0f / std::sqrt(var + eps_);
    y->row(i) = ((x.row(i).array() - mean) * inv).matrix().cwiseProduct(g.transpose()) + b.transpose();
  }
}

void LayerNorm::Backward(const float* params, const Mat& x, const Mat& dy, Mat* dx, float* grads) const {
  CheckShape("LayerNorm::Backward", "x", x, -1, n_);
  CheckShape("LayerNorm::Backward", "dy", dy, x.rows(), n_);
  ConstVecMap g(params + g_, n_);
  VecMap dg(grads + g_, n_), db(grads + b_, n_);
  if (dx) dx->resize(x.rows(), n_);
  for (int i = 0; i < x.rows(); ++i) {
    const float mean = x.row(i).mean();
    const float var = (x.row(i).array() - mean).square().mean();
    const float inv = 1.0f / std::sqrt(var + eps_);
    const Eigen::RowVectorXf xhat = (x.row(i).array() - mean) * inv;
    dg += (dy.row(i).array() * xhat.array()).matrix().transpose();
    db += dy.row(i).transpose();
    if (dx) {
      const Eigen::RowVectorXf dxhat = dy.row(i).cwiseProduct(g.transpose());
      const float m1 = dxhat.mean(), m2 = (dxhat.array() * xhat.array()).mean();
      dx->row(i) = ((dxhat.array() - m1 - xhat.array() * m2) * inv).matrix();
    }
  }
}

}  // namespace evolve::nn
