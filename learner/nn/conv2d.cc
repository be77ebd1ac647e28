#include "learner/nn/conv2d.h"

#include <cmath>
#include <stdexcept>

#include "learner/nn/check.h"

namespace evolve::nn {

Conv2d::Conv2d(ParameterLayout* layout, const std::string& name, int cin, int cout, int h, int w, int k,
               int stride, int pad)
    : cin_(cin), cout_(cout), h_(h), w_(w), k_(k), stride_(stride), pad_(pad) {
  ho_ = (h + 2 * pad - k) / stride + 1;
  wo_ = (w + 2 * pad - k) / stride + 1;
  if (ho_ <= 0 || wo_ <= 0) {
    throw std::invalid_argument(name + ": kernel " + std::to_string(k) + " does not fit a " + std::to_string(h) +
                                "x" + std::to_string(w) + " input");
  }
  w_off_ = layout->Add(name + ".weight", cout * cin * k * k);
  b_off_ = layout->Add(name + ".bias", cout);
}

void Conv2d::Init(float* params, std::mt19937_64& rng) const {
  const float bound = std::sqrt(6.0f / (cin_ * k_ * k_));
  std::uniform_real_distribution<float> u(-bound, bound);
  for (int i = 0; i < cout_ * cin_ * k_ * k_; ++i) params[w_off_ + i] = u(rng);
  for (int i = 0; i < cout_; ++i) params[b_off_ + i] = 0.0f;
}

void Conv2d::Im2Col(const float* x, Mat* cols) const {
  cols->resize(cin_ * k_ * k_, ho_ * wo_);
  for (int c = 0; c < cin_; ++c)
    for (int ky = 0; ky < k_; ++ky)
      for (int kx = 0; kx < k_; ++kx) {
        float* row = cols->data() + ((c * k_ + ky) * k_ + kx) * ho_ * wo_;
        for (int oy = 0; oy < ho_; ++oy) {
          const int iy = oy * stride_ - pad_ + ky;
          for (int ox = 0; ox < wo_; ++ox) {
            const int ix = ox * stride_ - pad_ + kx;
            row[oy * wo_ + ox] = (iy >= 0 && iy < h_ && ix >= 0 && ix < w_) ? x[(c * h_ + iy) * w_ + ix] : 0.0f;
          }
        }
      }
}

void Conv2d::Col2ImAdd(const Mat& cols, float* dx) const {
  for (int c = 0; c < cin_; ++c)
    for (int ky = 0; ky < k_; ++ky)
      for (int kx = 0; kx < k_; ++kx) {
        const float* row = cols.data() + ((c * k_ + ky) * k_ + kx) * ho_ * wo_;
        for (int oy = 0; oy < ho_; ++oy) {
          const int iy = oy * stride_ - pad_ + ky;
          if (iy < 0 || iy >= h_) continue;
          for (int ox = 0; ox < wo_; ++ox) {
            const int ix = ox * stride_ - pad_ + kx;
            if (ix >= 0 && ix < w_) dx[(c * h_ + iy) * w_ + ix] += row[oy * wo_ + ox];
          }
        }
      }
}

void Conv2d::Forward(const float* params, const Mat& x, Mat* y) const {
  CheckShape("Conv2d::Forward", "x", x, -1, in_size());
  ConstMatMap W(params + w_off_, cout_, cin_ * k_ * k_);
  ConstVecMap b(params + b_off_, cout_);
  y->resize(x.rows(), out_size());
  Mat cols;
  for (int i = 0; i < x.rows(); ++i) {
    Im2Col(x.data() + i * x.cols(), &cols);
    MatMap out(y->data() + i * y->cols(), cout_, ho_ * wo_);
    out.noalias() = W * cols;
    out.colwise() += b;
  }
}

void Conv2d::Backward(const float* params, const Mat& x, const Mat& dy, Mat* dx, float* grads) const {
  CheckShape("Conv2d::Backward", "x", x, -1, in_size());
  CheckShape("Conv2d::Backward", "dy", dy, x.rows(), out_size());
  ConstMatMap W(params + w_off_, cout_, cin_ * k_ * k_);
  MatMap dW(grads + w_off_, cout_, cin_ * k_ * k_);
  VecMap db(grads + b_off_, cout_);
  if (dx) dx->setZero(x.rows(), in_size());
  Mat cols, dcols;
  for (int i = 0; i < x.rows(); ++i) {
    ConstMatMap g(dy.data() + i * dy.cols(), cout_, ho_ * wo_);
    Im2Col(x.data() + i * x.cols(), &cols);
    dW.noalias() += g * cols.transpose();
    db += g.rowwise().sum();
    if (dx) {
      dcols.noalias() = W.transpose() * g;
      Col2ImAdd(dcols, dx->data() + i * dx->cols());
    }
  }
}

}  // namespace evolve::nn
