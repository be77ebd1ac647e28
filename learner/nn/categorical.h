#pragma once
/// @file
/// Factorised categorical distributions over discrete tokens: logits of shape
/// (n, tokens * bins), one softmax per token. Gives log-probabilities of chosen tokens,
/// cross-entropy against targets, sampling with a temperature and argmax, and the gradient
/// of a weighted sum of chosen-token log-probabilities (what SFT and GRPO need).

#include <cstdint>
#include <random>
#include <vector>

#include "learner/nn/tensor.h"

namespace evolve::nn {

class Categorical {
 public:
  Categorical(int tokens, int bins) : tokens_(tokens), bins_(bins) {}

  /// Log-probability of each chosen token: `choice` (n * tokens) -> (n, tokens).
  Mat LogProb(const Mat& logits, const std::vector<int>& choice, float temperature = 1.0f) const;
  /// Mean cross-entropy over all n * tokens targets; writes d(loss)/d(logits) into `dlogits`.
  /// With `smooth_bins` > 0 each target is a Gaussian of that standard deviation (in bins)
  /// around the target bin, truncated at 3 sigma and renormalised, so neighbouring bins of
  /// an ordered action share the evidence; 0 is the one-hot target.
  float CrossEntropy(const Mat& logits, const std::vector<int>& target, Mat* dlogits, float smooth_bins = 0) const;
  /// d(sum_ij weight(i,j) * log p(choice_ij))/d(logits) at `temperature`.
  void LogProbGrad(const Mat& logits, const std::vector<int>& choice, const Mat& weight, float temperature,
                   Mat* dlogits) const;
  /// Samples one bin per token with softmax(logits / temperature).
  std::vector<int> Sample(const Mat& logits, float temperature, std::mt19937_64& rng) const;
  /// Samples one bin per token from softmax(logits / temperature) restricted to the bins
  /// within `window` of the token's most likely bin (renormalised there), so a sample
  /// varies the argmax's choice locally and never jumps to a distant mode of the token's
  /// distribution. `window` >= 1 (0 would be the argmax); one uniform draw per token, as
  /// Sample.
  std::vector<int> SampleWindow(const Mat& logits, float temperature, int window, std::mt19937_64& rng) const;
  /// The most likely bin per token.
  std::vector<int> Argmax(const Mat& logits) const;
  /// The mean over `members` (each (n, tokens * bins), at least one, the same shape) of
  /// their per-token log-softmax: the logits of the normalised product of the members'
  /// distributions (a product of experts). Argmax and Sample take it as they take logits.
  Mat MeanLogSoftmax(const std::vector<const Mat*>& members) const;

  int tokens() const { return tokens_; }
  int bins() const { return bins_; }

 private:
  int tokens_, bins_;
};

}  // namespace evolve::nn
