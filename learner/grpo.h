#pragma once
/// @file
/// GRPO (DESIGN.md section 5.2) as pure functions: group-normalised advantages with
/// dynamic sampling, and the clipped per-token surrogate with its gradient with respect to
/// the current log-probabilities. No entropy bonus; a KL penalty to the reference (SFT)
/// policy is an option, off by default (SimpleVLA-RL, RLinf defaults have none).
/// Stateless; thread-safe.

#include <optional>
#include <vector>

namespace evolve {

struct GrpoOptions {
  double clip_low = 0.2;    ///< rho is clipped to [1 - clip_low, 1 + clip_high]
  double clip_high = 0.28;
  double std_eps = 1e-6;
  /// The group's reward std is taken as at least this (0: plain GRPO). Rewards that differ
  /// by critic noise alone (a spread of 0.01) otherwise become advantages of +-1, a full
  /// step on noise; with a floor f such a group moves the policy spread / f as much.
  double std_floor = 0.0;
  /// Negative advantages are taken as 0: only the group's better-than-average rollouts are
  /// reinforced, none is pushed down (false: plain GRPO). Long task 2 trained alone with the
  /// oracle reward lost its argmax success through GRPO's own updates (README, "Long task 2
  /// trained alone"); pushing down the failures' tokens moves the argmax where the failures
  /// share it.
  bool positive_only = false;
  /// Weight of the KL penalty to the reference policy, beta * mean over tokens of
  /// exp(r) - r - 1 with r = logp_ref - logp (the k3 estimator, >= 0, zero on the
  /// reference); 0: none. It holds the policy near its SFT start against a reward the
  /// policy learns to fool.
  double kl_beta = 0.0;
  /// The first `frozen_params` parameters are held where they are: their gradient is zeroed
  /// before each Adam step (VlaPolicy::encoder_params() freezes the vision-language encoder,
  /// so test-time training moves the action head only); 0: every parameter trains.
  int frozen_params = 0;
  /// Trust region (GrpoUpdate; 0: none): after each Adam step the mean KL from the policy
  /// before the update to the updated one, over the guard rollouts' sampled tokens (the k3
  /// estimator), may be at most max_kl. A step past it is halved back towards the
  /// parameters before it until it is not (at most kTrustBacktracks halvings, then the step
  /// is undone), and no further epoch follows. Each update is bounded on its own, so the
  /// groups applied one after another in an iteration get the same bound each.
  double max_kl = 0.0;
  /// Threads of the update's gradient (GroupGradient), [1, 256]: the group's row slices
  /// split into contiguous runs, one per thread, summed in order. 1: one thread, the
  /// published figures; another count gives other weights in the last bits (deterministic
  /// for that count).
  int threads = 1;
  /// Gradient surgery (PCGrad, Yu et al. 2020) in a step over several groups (GroupMember::
  /// part): each group's gradient has its component along every other group's gradient
  /// removed where the two conflict (negative dot product), the others taken in a seeded
  /// random order, before the step's mean; false: the plain mean of the step's loss, as the
  /// published figures. One group per step: nothing to project, the same step.
  bool gradient_surgery = false;
};

/// A_i = (R_i - mean(R)) / (max(std(R), std_floor) + eps), population std (then max(A_i, 0)
/// with positive_only). Returns nothing when every
/// reward of the group is equal (dynamic sampling drops such groups and refills them).
std::optional<std::vector<double>> GroupAdvantages(const std::vector<double>& rewards, const GrpoOptions& options = {});

/// Per-token loss -min(rho A, clip(rho) A) with rho = exp(logp - logp_old), averaged over
/// the tokens; writes d(loss)/d(logp) for every token into `dlogp` (same length).
double ClippedSurrogate(const std::vector<double>& logp, const std::vector<double>& logp_old,
                        const std::vector<double>& advantage, std::vector<double>* dlogp,
                        const GrpoOptions& options = {});

/// beta * mean over tokens of exp(r) - r - 1, r = logp_ref - logp; adds its derivative
/// with respect to logp, beta * (1 - exp(r)) / n, to `dlogp` (same length as logp).
/// Throws std::invalid_argument when the lengths differ.
double KlPenalty(const std::vector<double>& logp, const std::vector<double>& logp_ref, double beta,
                 std::vector<double>* dlogp);

}  // namespace evolve
