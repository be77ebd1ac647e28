#pragma once
/// @file
/// The GRPO loss of a batch of policy chunks: each row of the batch is one observation at
/// which the rollout sampled a chunk (56 tokens) at `temperature`, with the log-probability
/// the sampling policy gave each token and the advantage of the rollout it belongs to. The
/// loss is the clipped surrogate averaged over all tokens of the batch (grpo.h); its
/// gradient with respect to the parameters is accumulated into a caller-supplied buffer.

#include <vector>

#include "learner/grpo.h"
#include "learner/vla_policy.h"

namespace evolve {

struct GrpoBatch {
  VlaPolicy::Batch observations;
  std::vector<int> tokens;        ///< n * 56 sampled bins
  std::vector<double> logp_old;   ///< n * 56 log-probabilities under the sampling policy
  std::vector<double> advantage;  ///< n, one per row (the rollout's advantage)
  std::vector<double> logp_ref;   ///< n * 56 under the reference policy; needed when options.kl_beta > 0
};

/// Returns the loss (with options.kl_beta > 0, plus the KL penalty to batch.logp_ref); adds d(loss)/d(params) to `grads` (num_params floats). `ws` is the
/// caller's workspace (one per thread).
double GrpoLossAndGradient(const VlaPolicy& policy, const float* params, const GrpoBatch& batch, float temperature,
                           const GrpoOptions& options, VlaPolicy::Workspace* ws, float* grads);

}  // namespace evolve
