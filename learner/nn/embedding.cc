#include "learner/nn/embedding.h"

#include <stdexcept>

#include "learner/nn/check.h"

namespace evolve::nn {

Embedding::Embedding(ParameterLayout* layout, const std::string& name, int vocab, int dim)
    : vocab_(vocab), dim_(dim) {
  off_ = layout->Add(name + ".table", vocab * dim);
}

void Embedding::Init(float* params, std::mt19937_64& rng) const {
  std::normal_distribution<float> n(0.0f, 0.1f);
  for (int i = 0; i < vocab_ * dim_; ++i) params[off_ + i] = n(rng);
}

void Embedding::Forward(const float* params, const TokenBatch& tokens, Mat* y) const {
  y->setZero(static_cast<int>(tokens.size()), dim_);
  for (size_t i = 0; i < tokens.size(); ++i) {
    if (tokens[i].empty()) continue;
    for (int t : tokens[i]) {
      if (t < 0 || t >= vocab_) throw std::out_of_range("token id " + std::to_string(t) + " outside [0, " + std::to_string(vocab_) + ")");
      y->row(i) += ConstVecMap(params + off_ + t * dim_, dim_).transpose();
    }
    y->row(i) /= static_cast<float>(tokens[i].size());
  }
}

void Embedding::Backward(const TokenBatch& tokens, const Mat& dy, float* grads) const {
  CheckShape("Embedding::Backward", "dy", dy, static_cast<long>(tokens.size()), dim_);
  for (size_t i = 0; i < tokens.size(); ++i) {
    if (tokens[i].empty()) continue;
    const float scale = 1.0f / tokens[i].size();
    for (int t : tokens[i]) VecMap(grads + off_ + t * dim_, dim_) += scale * dy.row(i).transpose();
  }
}

}  // namespace evolve::nn
