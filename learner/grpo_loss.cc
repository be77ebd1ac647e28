#include "learner/grpo_loss.h"

#include <stdexcept>

namespace evolve {

double GrpoLossAndGradient(const VlaPolicy& policy, const float* params, const GrpoBatch& b, float temperature,
                           const GrpoOptions& options, VlaPolicy::Workspace* ws, float* grads) {
  const int n = b.observations.size();
  if (static_cast<int>(b.tokens.size()) != n * kTokens || static_cast<int>(b.logp_old.size()) != n * kTokens ||
      static_cast<int>(b.advantage.size()) != n) {
    throw std::invalid_argument("GRPO batch arrays disagree with its " + std::to_string(n) + " rows");
  }
  policy.Forward(params, b.observations, ws);
  const nn::Mat lp = policy.head().LogProb(ws->logits, b.tokens, temperature);
  std::vector<double> logp(n * kTokens), adv(n * kTokens), dlogp;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < kTokens; ++j) {
      logp[i * kTokens + j] = lp(i, j);
      adv[i * kTokens + j] = b.advantage[i];
    }
  double loss = ClippedSurrogate(logp, b.logp_old, adv, &dlogp, options);
  if (options.kl_beta > 0) {
    if (static_cast<int>(b.logp_ref.size()) != n * kTokens)
      throw std::invalid_argument("GRPO batch: kl_beta " + std::to_string(options.kl_beta) + " needs " +
                                  std::to_string(n * kTokens) + " reference log-probabilities, got " +
                                  std::to_string(b.logp_ref.size()));
    loss += KlPenalty(logp, b.logp_ref, options.kl_beta, &dlogp);
  }
  nn::Mat weight(n, kTokens);
  for (int i = 0; i < n * kTokens; ++i) weight.data()[i] = static_cast<float>(dlogp[i]);
  nn::Mat dlogits;
  policy.head().LogProbGrad(ws->logits, b.tokens, weight, temperature, &dlogits);
  policy.Backward(params, b.observations, ws, dlogits, grads);
  return loss;
}

}  // namespace evolve
