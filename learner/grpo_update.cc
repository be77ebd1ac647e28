#include "learner/grpo_update.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "learner/grpo_loss.h"

namespace evolve {
namespace {
constexpr int kUpdateRows = 64;  // rows per gradient pass, bounding activation memory
}  // namespace

double GroupGradient(const VlaPolicy& policy, const float* params, const std::vector<GroupMember>& members,
                     float temperature, VlaPolicy::Workspace* ws, float* grads, const GrpoOptions& options,
                     const float* ref_params) {
  if (options.kl_beta > 0 && !ref_params)
    throw std::invalid_argument("kl_beta " + std::to_string(options.kl_beta) + " needs the reference parameters");
  int rows = 0;
  for (const auto& m : members) rows += m.rollout->chunks.size();
  if (rows == 0) return 0;
  const int image = policy.config().image;
  GrpoBatch batch;
  nn::Vec part(policy.num_params());
  Eigen::Map<nn::Vec> total(grads, policy.num_params());
  double loss = 0;
  for (const auto& m : members) {
    const RolloutResult& r = *m.rollout;
    for (int lo = 0; lo < r.chunks.size(); lo += kUpdateRows) {
      const int n = std::min(kUpdateRows, r.chunks.size() - lo);
      VlaPolicy::ResizeBatch(n, image, &batch.observations);
      batch.observations.images = r.chunks.images.middleRows(lo, n);
      batch.observations.proprio = r.chunks.proprio.middleRows(lo, n);
      batch.observations.tokens.assign(r.chunks.tokens.begin() + lo, r.chunks.tokens.begin() + lo + n);
      batch.tokens.assign(r.chunk_tokens.begin() + lo * kTokens, r.chunk_tokens.begin() + (lo + n) * kTokens);
      batch.logp_old.assign(r.chunk_logp.begin() + lo * kTokens, r.chunk_logp.begin() + (lo + n) * kTokens);
      batch.advantage.assign(n, m.advantage);
      if (options.kl_beta > 0) {  // the reference's log-probabilities of the sampled tokens
        policy.Forward(ref_params, batch.observations, ws);
        const nn::Mat lp = policy.head().LogProb(ws->logits, batch.tokens, temperature);
        batch.logp_ref.resize(static_cast<size_t>(n) * kTokens);
        for (int i = 0; i < n * kTokens; ++i) batch.logp_ref[i] = lp.data()[i];
      }
      part.setZero();
      const double l = GrpoLossAndGradient(policy, params, batch, temperature, options, ws, part.data());
      const float w = static_cast<float>(n) / rows;  // the mean over all the group's tokens
      total += part * w;
      loss += l * w;
    }
  }
  return loss;
}

double GrpoUpdate(const VlaPolicy& policy, nn::Vec* params, nn::Adam* adam, const std::vector<GroupMember>& members,
                  float temperature, int epochs, VlaPolicy::Workspace* ws, const GrpoOptions& options,
                  const float* ref_params) {
  if (epochs < 1) throw std::invalid_argument("epochs must be >= 1, got " + std::to_string(epochs));
  if (members.empty()) throw std::invalid_argument("a GRPO group needs members");
  if (options.frozen_params < 0 || options.frozen_params > policy.num_params())
    throw std::invalid_argument("frozen_params must be in [0, " + std::to_string(policy.num_params()) + "], got " +
                                std::to_string(options.frozen_params));
  nn::Vec grads(policy.num_params());
  double first = 0;
  for (int e = 0; e < epochs; ++e) {
    grads.setZero();
    const double loss = GroupGradient(policy, params->data(), members, temperature, ws, grads.data(), options, ref_params);
    if (e == 0) first = loss;
    grads.head(options.frozen_params).setZero();  // before the step: the clip norm is the trained part's
    adam->Step(params, &grads);
  }
  return first;
}

}  // namespace evolve
