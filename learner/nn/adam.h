#pragma once
/// @file
/// Adam over a flat parameter vector, with global-norm gradient clipping. Holds its moment
/// vectors. Step() is called from one thread at a time; it may spread its element-wise
/// update over several (ParallelChunks), with the same bits as on one.

#include <cstdint>

#include "learner/nn/tensor.h"

namespace evolve::nn {

class Adam {
 public:
  struct Options {
    float lr = 1e-3f, beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f;
    float clip_norm = 1.0f;  ///< <= 0 disables clipping
    /// Learning-rate warm-up: step t (from 1) of the first `warmup_steps` uses lr * t /
    /// warmup_steps, later steps lr (0: none). The step count is part of State(), so a
    /// restored optimizer resumes the warm-up where it stopped.
    int warmup_steps = 0;
  };
  /// Throws std::invalid_argument for warmup_steps < 0.
  Adam(int size, Options options);
  /// Applies one update from `grads` (clipped in place). Returns the pre-clip norm.
  /// `threads` (>= 1; fewer count as 1) share the element-wise update, in cache-sized
  /// pieces; the norm is taken on the caller's thread. Every result is the same to the bit
  /// for any `threads` and as the whole-vector update it replaces (tests check).
  /// Throws std::invalid_argument when a size differs from the optimizer's.
  float Step(Vec* params, Vec* grads, int threads = 1);
  int64_t steps() const { return t_; }
  Options& options() { return options_; }
  /// Moments and step count, for checkpoints: [m, v, t].
  Vec State() const;
  void SetState(const Vec& state);

 private:
  Options options_;
  Vec m_, v_;
  int64_t t_ = 0;
};

}  // namespace evolve::nn
