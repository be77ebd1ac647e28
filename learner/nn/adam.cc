#include "learner/nn/adam.h"

#include <cmath>
#include <stdexcept>

#include "learner/nn/parallel_chunks.h"

namespace evolve::nn {

Adam::Adam(int size, Options options) : options_(options), m_(Vec::Zero(size)), v_(Vec::Zero(size)) {
  if (options_.warmup_steps < 0)
    throw std::invalid_argument("Adam: warmup_steps " + std::to_string(options_.warmup_steps) + " < 0");
}

float Adam::Step(Vec* params, Vec* grads, int threads) {
  if (grads->size() != m_.size() || params->size() != m_.size()) {
    throw std::invalid_argument("Adam: parameter count " + std::to_string(params->size()) + " != " +
                                std::to_string(m_.size()));
  }
  CheckVecAligned(params->data(), "Adam: params");
  CheckVecAligned(grads->data(), "Adam: grads");
  const float norm = grads->norm();
  const bool clip = options_.clip_norm > 0 && norm > options_.clip_norm;
  const float scale = clip ? options_.clip_norm / norm : 1.0f;
  ++t_;
  const float c1 = 1 - std::pow(options_.beta1, static_cast<float>(t_));
  const float c2 = 1 - std::pow(options_.beta2, static_cast<float>(t_));
  float lr = options_.lr;
  if (t_ < options_.warmup_steps) lr *= static_cast<float>(t_) / static_cast<float>(options_.warmup_steps);
  const float b1 = options_.beta1, b2 = options_.beta2, eps = options_.eps;
  // Each piece runs the whole-vector expressions of before on its own elements, all four
  // while they are in cache (parallel_chunks.h: the same bits).
  ParallelChunks(m_.size(), threads, [&](int64_t lo, int64_t n) {
    AlignedVecMap g(grads->data() + lo, n), m(m_.data() + lo, n), v(v_.data() + lo, n), p(params->data() + lo, n);
    if (clip) g *= scale;
    m = b1 * m + (1 - b1) * g;
    v = b2 * v + (1 - b2) * g.cwiseProduct(g);
    p.array() -= lr * (m.array() / c1) / ((v.array() / c2).sqrt() + eps);
  });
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
