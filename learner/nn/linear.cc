#include "learner/nn/linear.h"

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
