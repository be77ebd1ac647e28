#pragma once
/// @file
/// Several scored rollouts stepped together, as EnvPool steps its environments (issue 15
/// §3). At every chunk boundary each rollout still going renders its cameras and names the
/// frame pairs its progress check needs; the pairs of all of them go to the critic in one
/// call; then one batched policy forward gives every rollout that goes on its chunk, and
/// each env executes its own. Rollouts end at their own step (done, horizon, unstable,
/// unsafe, halted); the call returns when every one has ended.
///
/// Each rollout keeps its own env, renderer, sampling seed and progress estimator; the
/// forward runs with VlaPolicy::Rows::kAsAlone (every row, to the bit, a batch-1 forward),
/// and the critic's answer to a pair does not depend on the pairs beside it (PairScorer).
/// So every rollout is bit for bit the one RunScoredRollout gives alone: what an actor
/// produces does not depend on how many environments it steps at once (tests check).
/// One thread; the envs, renderers and policy are the caller's and outlive the call.

#include <functional>
#include <vector>

#include "actor/scored_rollout.h"

namespace evolve {

/// One rollout of a lockstep batch: its scene (reset by the caller) and its options.
struct LockstepMember {
  SimEnv* env = nullptr;
  SceneRenderer* renderer = nullptr;  ///< the env's own, at a size that is a multiple of the policy's input
  ScoredRolloutOptions options;
};

/// Runs every member to its end, in lockstep. `critic` gets the pairs of every member at a
/// boundary in one call (so the members must share their task's instruction, which the
/// caller binds into it); it is not called in oracle mode and may be empty there.
/// `service`, when given, is called once per boundary (an actor's LCM traffic); its time,
/// the critic's and the batched forward's are added to the first member's `times`.
/// Results come in the members' order. Throws std::invalid_argument as RunScoredRollout,
/// and whatever `critic` throws (then no result is returned).
std::vector<ScoredRollout> RunLockstepRollouts(const VlaPolicy& policy, const float* params,
                                               const std::vector<LockstepMember>& members, const CriticFn& critic,
                                               const std::function<void()>& service = {});

}  // namespace evolve
