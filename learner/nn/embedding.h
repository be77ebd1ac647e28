#pragma once
/// @file
/// Token embedding, pooled: each sample's tokens are looked up in a (vocab, dim) table and
/// averaged (a bag of words), giving (n, dim). Token ids outside [0, vocab) are an error.

#include <random>
#include <vector>

#include "learner/nn/tensor.h"

namespace evolve::nn {

using TokenBatch = std::vector<std::vector<int>>;

class Embedding {
 public:
  Embedding(ParameterLayout* layout, const std::string& name, int vocab, int dim);
  /// N(0, 0.1) entries.
  void Init(float* params, std::mt19937_64& rng) const;
  void Forward(const float* params, const TokenBatch& tokens, Mat* y) const;
  void Backward(const TokenBatch& tokens, const Mat& dy, float* grads) const;
  int dim() const { return dim_; }
  int vocab() const { return vocab_; }

 private:
  int vocab_, dim_, off_;
};

}  // namespace evolve::nn
