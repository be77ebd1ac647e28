#include "learner/nn/channel_mean.h"

#include <cassert>

namespace evolve::nn {

void ChannelMean::Forward(const Mat& x, Mat* y) const {
  assert(x.cols() == static_cast<Eigen::Index>(c_) * hw_);
  y->resize(x.rows(), c_);
  const float inv = 1.0f / static_cast<float>(hw_);
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    for (int c = 0; c < c_; ++c) (*y)(i, c) = x.row(i).segment(static_cast<Eigen::Index>(c) * hw_, hw_).sum() * inv;
}

void ChannelMean::Backward(const Mat& dy, Mat* dx) const {
  dx->setZero(dy.rows(), static_cast<Eigen::Index>(c_) * hw_);
  AddBackward(dy, dx);
}

void ChannelMean::AddBackward(const Mat& dy, Mat* dx) const {
  assert(dx->rows() == dy.rows() && dx->cols() == static_cast<Eigen::Index>(c_) * hw_);
  const float inv = 1.0f / static_cast<float>(hw_);
  for (Eigen::Index i = 0; i < dy.rows(); ++i)
    for (int c = 0; c < c_; ++c) dx->row(i).segment(static_cast<Eigen::Index>(c) * hw_, hw_).array() += dy(i, c) * inv;
}

}  // namespace evolve::nn
