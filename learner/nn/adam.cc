#include "learner/nn/adam.h"

#include <cmath>
#include <stdexcept>

namespace evolve::nn {

Adam::Adam(int size, Options options) : options_(options), m_(Vec::Zero(size)), v_(Vec::Zero(size)) {
  if (options_.warmup_steps < 0)
    throw std::invalid_argument("Adam: warmup_steps " + std::to_string(options_.warmup_steps) + " < 0");
}

float Adam::Step(Vec* params, Vec* grads) {
  if (grads->size() != m_.size() || params->size() != m_.size()) {
    throw std::invalid_argument("Adam: parameter count " + std::to_string(params->size()) + " != " +
                                std::to_string(m_.size()));
  }
  const float norm = grads->norm();
  if (options_.clip_norm > 0 && norm > options_.clip_norm) *grads *= options_.clip_norm / norm;
  ++t_;
  m_ = options_.beta1 * m_ + (1 - options_.beta1) * *grads;
  v_ = options_.beta2 * v_ + (1 - options_.beta2) * grads->cwiseProduct(*grads);
  const float c1 = 1 - std::pow(options_.beta1, static_cast<float>(t_));
  const float c2 = 1 - std::pow(options_.beta2, static_cast<float>(t_));
  float lr = options_.lr;
  if (t_ < options_.warmup_steps) lr *= static_cast<float>(t_) / static_cast<float>(options_.warmup_steps);
  params->array() -= lr * (m_.array() / c1) / ((v_.array() / c2).sqrt() + options_.eps);
  return norm;
}

Vec Adam::State() const {
  Vec s(2 * m_.size() + 1);
  s << m_, v_, static_cast<float>(t_);
  return s;
}

void Adam::SetState(const Vec& s) {
  if (s.size() != 2 * m_.size() + 1) throw std::invalid_argument("Adam state of the wrong size");
  m_ = s.head(m_.size());
  v_ = s.segment(m_.size(), m_.size());
  t_ = static_cast<int64_t>(s[s.size() - 1]);
}

}  // namespace evolve::nn
