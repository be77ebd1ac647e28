#pragma once
/// @file
/// The GRPO update of one group (DESIGN.md section 5.2), shared by the single-process loop
/// and the learner process: every chunk a member rollout sampled becomes a row of the
/// clipped surrogate with that rollout's advantage and the log-probabilities its sampling
/// policy gave (so rollouts made by older weights are importance-corrected); the loss is the
/// mean over all tokens of the group. Stateless functions; the caller owns the workspace
/// (one per thread) and the optimizer.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "learner/demo_anchor.h"
#include "learner/grpo.h"
#include "learner/nn/adam.h"
#include "learner/rollout_record.h"
#include "learner/vla_policy.h"

namespace evolve {

/// One rollout of a group: its recorded chunks (record_chunks) and its advantage.
struct GroupMember {
  const RolloutResult* rollout = nullptr;
  double advantage = 0;
  /// Which group of a step over several groups the rollout belongs to (the unit of
  /// GrpoOptions::gradient_surgery); ignored otherwise.
  int part = 0;
};

/// What gradient surgery did: group pairs compared, and of them the conflicting ones (whose
/// gradients had a negative dot product when the first was projected); the sum over the
/// pairs of the cosine between the two original gradients and of its absolute value (near
/// 0: the groups' gradients are nearly orthogonal, and the projection changes little).
struct SurgeryStats {
  long pairs = 0, conflicts = 0;
  double cos_sum = 0, abs_cos_sum = 0;
  void Add(const SurgeryStats& o) {
    pairs += o.pairs;
    conflicts += o.conflicts;
    cos_sum += o.cos_sum;
    abs_cos_sum += o.abs_cos_sum;
  }
};

/// PCGrad on `grads` (one gradient per group, each num_params floats, in place): for each
/// g_i, for every other g_j in a random order drawn from `seed` (and i), where g_i . g_j < 0
/// g_i -= (g_i . g_j / |g_j|^2) g_j, against the original g_j. Returns the sum of the
/// projected gradients. A gradient of zero norm is skipped as a g_j. Throws
/// std::invalid_argument for an empty list or gradients of different sizes.
nn::Vec ProjectConflicting(std::vector<nn::Vec>* grads, uint64_t seed, SurgeryStats* stats = nullptr);

/// Adds d(loss)/d(params) of the group's loss to `grads` (num_params floats) and returns
/// the loss. Rows are processed in slices of at most 64 to bound activation memory. With
/// options.kl_beta > 0 the loss includes the KL penalty to the policy at `ref_params`
/// (num_params floats, required then; the SFT start), at the same temperature.
double GroupGradient(const VlaPolicy& policy, const float* params, const std::vector<GroupMember>& members,
                     float temperature, VlaPolicy::Workspace* ws, float* grads, const GrpoOptions& options = {},
                     const float* ref_params = nullptr);

/// Halvings of a step past the trust region before the step is undone.
inline constexpr int kTrustBacktracks = 4;
/// Every kTrustStride-th chunk of each guard rollout is a row of the trust region's KL (a
/// sample of the iteration's states; two forwards of it per step, measured in evolve ttt's
/// learner as time_update_s).
inline constexpr int kTrustStride = 16;

/// The log-probabilities at `params` of the sampled tokens of every kTrustStride-th chunk
/// of `guard` (56 per chunk, rollout by rollout).
std::vector<double> GuardLogp(const VlaPolicy& policy, const float* params, const std::vector<GroupMember>& guard,
                              float temperature, VlaPolicy::Workspace* ws);
/// The same tokens' log-probabilities as recorded at sampling (RolloutResult::chunk_logp).
std::vector<double> RecordedGuardLogp(const std::vector<GroupMember>& guard);
/// Mean of the k3 estimator exp(r) - r - 1, r = ref - logp: an approximate KL from the
/// policy of `ref` to that of `logp` on tokens sampled near the first, >= 0; 0 when empty.
/// Throws std::invalid_argument when the lengths differ.
double MeanK3(const std::vector<double>& ref, const std::vector<double>& logp);
/// MeanK3(RecordedGuardLogp(guard), GuardLogp(...)): the KL from the sampling policy.
double SampledKl(const VlaPolicy& policy, const float* params, const std::vector<GroupMember>& guard, float temperature,
                 VlaPolicy::Workspace* ws);

/// What the trust region did in one GrpoUpdate.
struct TrustRegionStats {
  int steps = 0;        ///< Adam steps taken
  int backtracked = 0;  ///< of them, halved back into the region
  int undone = 0;       ///< of them, still outside after kTrustBacktracks halvings: undone
  double kl_max = 0;    ///< the largest KL a step ended on (after its halvings)
  double step_kl_sum = 0, step_kl_max = 0;  ///< the KL each full step reached (to set the bound by)
  /// Adds `o`'s counts and takes the larger maxima.
  void Add(const TrustRegionStats& o) {
    steps += o.steps;
    backtracked += o.backtracked;
    undone += o.undone;
    kl_max = std::max(kl_max, o.kl_max);
    step_kl_sum += o.step_kl_sum;
    step_kl_max = std::max(step_kl_max, o.step_kl_max);
  }
};

/// `epochs` Adam steps on the group's loss (epoch e > 0 recomputes the gradient at the
/// updated parameters; the ratio clip bounds how far they move); options.frozen_params
/// leading parameters are left unchanged. With options.max_kl > 0 each step is held to the
/// trust region measured on `guard` (nullptr: the members; the learner passes every group
/// of the iteration, so that a step for one task may not move the policy far on another's
/// states), and `stats` (optional) has what it did added to it. Returns the first loss. Throws
/// std::invalid_argument for epochs < 1, an empty group, max_kl < 0 or frozen_params outside
/// [0, num_params]. With `anchor` (optional) every step's gradient also has the anchor's
/// behaviour cloning on the demonstrations added (DemoAnchor; its batch is drawn by the
/// optimizer's step count, so a resumed run draws the same). With options.gradient_surgery
/// the members' parts are the step's groups (ProjectConflicting, seeded by the optimizer's
/// step count); `surgery` (optional) has its counts added.
double GrpoUpdate(const VlaPolicy& policy, nn::Vec* params, nn::Adam* adam, const std::vector<GroupMember>& members,
                  float temperature, int epochs, VlaPolicy::Workspace* ws, const GrpoOptions& options = {},
                  const float* ref_params = nullptr, const std::vector<GroupMember>* guard = nullptr,
                  TrustRegionStats* stats = nullptr, DemoAnchor* anchor = nullptr, SurgeryStats* surgery = nullptr);

}  // namespace evolve
