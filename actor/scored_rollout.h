#pragma once
/// @file
/// One test-time-training rollout as DESIGN.md sections 5.3 and 5.4 define it: the policy
/// samples chunks at a temperature from the env's current state; every Δ_check steps the
/// accumulative progress estimator asks the critic about frame pairs, and the rollout ends
/// when the estimate passes τ or at the horizon; the reward is the estimator's. Where the
/// critic's answers come from is the caller's: a local model (the single-process loop) or
/// the LCM critic pool (evolve-actor).
///
/// Only the reward mode "oracle" (a baseline) consults the simulator's success; for every
/// other mode no code path here reaches it (GoalOracle counts its calls; tests check).
/// One thread; env, renderer and policy belong to the caller and outlive the call.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "actor/sim/scene_renderer.h"
#include "actor/sim/sim_env.h"
#include "actor/policy_rollout.h"
#include "learner/vla_policy.h"

namespace evolve {

struct ScoredRolloutOptions {
  int horizon = 0;             ///< H_max, control steps
  float temperature = 1.6f;
  uint64_t seed = 0;           ///< sampling seed
  std::string reward = "interval";  ///< interval, vanilla, uniform-K, binary, oracle
  double tau = 0.95;
  int done_checks = 1;         ///< ProgressOptions::done_checks
  bool commit_final = false;   ///< TttConfig::commit_final
  /// Act with the argmax instead of sampling (TttConfig::greedy_members); the recorded
  /// log-probabilities are still those of the tokens at `temperature`.
  bool greedy = false;
  /// When set: render, policy and physics seconds (RolloutOptions::times), "critic" (asking
  /// the critic, request to answer) and "lcm" (the service hook) are added to it.
  TimeShares* times = nullptr;
  /// RolloutOptions::limits; a rollout they end as unsafe is rewarded 0 in every mode.
  const SafetyLimits* limits = nullptr;
  /// RolloutOptions::halt (an emergency stop); a halted rollout is abandoned: its
  /// result.halted is set and its reward means nothing.
  std::function<bool()> halt;
  /// When set: called at every chunk boundary with the step count, the agentview frame just
  /// rendered (size x size x 3, RGB, upright) and the critic's latest progress estimate in
  /// [0, 1] (-1 in oracle mode); for watching a run (frame_t), never for the reward.
  std::function<void(int step, const uint8_t* agentview, int size, double progress)> on_frame;
};

/// The critic's answers c in [-100, 100] for frame pairs; each frame is agentview
/// (s x s x 3) then eye_in_hand (s x s x 3), contiguous, s = the policy's input size.
using CriticFn = std::function<std::vector<double>(const std::vector<std::pair<const uint8_t*, const uint8_t*>>& pairs,
                                                   int image)>;

struct ScoredRollout {
  RolloutResult result;  ///< with recorded chunks
  double reward = 0;     ///< in [0, 1]
  int critic_calls = 0;
};

/// Runs one rollout from the env's current state (the caller resets it). `critic` is not
/// called in oracle mode and may be empty there. `service`, when given, is called at every
/// chunk boundary (an actor keeps its LCM traffic flowing). Throws std::invalid_argument
/// for an unknown reward mode or a horizon < 1.
ScoredRollout RunScoredRollout(const VlaPolicy& policy, const float* params, SimEnv& env, SceneRenderer& renderer,
                               const ScoredRolloutOptions& options, const CriticFn& critic,
                               const std::function<void()>& service = {});

}  // namespace evolve
