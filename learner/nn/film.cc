#include "learner/nn/film.h"

#include "learner/nn/check.h"

namespace evolve::nn {

void Film::Forward(const Mat& x, const Mat& cond, Mat* y) const {
  CheckShape("Film::Forward", "x", x, -1, static_cast<long>(c_) * p_);
  CheckShape("Film::Forward", "cond", cond, x.rows(), 2 * c_);
  y->resize(x.rows(), x.cols());
  for (int i = 0; i < x.rows(); ++i)
    for (int c = 0; c < c_; ++c) {
      const float g = 1.0f + cond(i, c), b = cond(i, c_ + c);
      const float* in = x.data() + i * x.cols() + c * p_;
      float* out = y->data() + i * y->cols() + c * p_;
      for (int p = 0; p < p_; ++p) out[p] = in[p] * g + b;
    }
}

void Film::Backward(const Mat& x, const Mat& cond, const Mat& dy, Mat* dx, Mat* dcond) const {
  CheckShape("Film::Backward", "x", x, -1, static_cast<long>(c_) * p_);
  CheckShape("Film::Backward", "cond", cond, x.rows(), 2 * c_);
  CheckShape("Film::Backward", "dy", dy, x.rows(), x.cols());
  dx->resize(x.rows(), x.cols());
  dcond->resize(x.rows(), 2 * c_);
  for (int i = 0; i < x.rows(); ++i)
    for (int c = 0; c < c_; ++c) {
      const float g = 1.0f + cond(i, c);
      const float* in = x.data() + i * x.cols() + c * p_;
      const float* d = dy.data() + i * dy.cols() + c * p_;
      float* out = dx->data() + i * dx->cols() + c * p_;
      float dg = 0, db = 0;
      for (int p = 0; p < p_; ++p) {
        out[p] = d[p] * g;
        dg += d[p] * in[p];
        db += d[p];
      }
      (*dcond)(i, c) = dg;
      (*dcond)(i, c_ + c) = db;
    }
}

}  // namespace evolve::nn
