#pragma once
/// @file
/// Replays a logged test-time rollout (learner/rollout_log.h) in the simulator and asks
/// the oracle how it ended: the offline half of the audit (issue 16 section 2). MuJoCo is
/// deterministic, so from the same init state the same executed actions reach the same
/// state bit for bit (StateHash compares them). Only this offline replay, after a run,
/// consults the oracle for a rollout scored by the critic. One thread; the env is the
/// caller's.

#include <cstdint>
#include <vector>

#include "actor/sim/safety_limits.h"
#include "actor/sim/sim_env.h"

namespace evolve {

struct ReplayOutcome {
  bool success_any = false;   ///< the goal held at some step
  bool success_end = false;   ///< the goal holds in the final state
  double final_progress = 0;  ///< fraction of the goal's predicates holding at the end
  int first_success_step = -1;
  int steps = 0;              ///< control steps replayed
  bool unstable = false;
  uint64_t state_hash = 0;    ///< StateHash of the final state
};

/// FNV-1a over the bits of time, qpos, qvel, act and the controls: equal states, equal
/// hashes (and a differing bit almost surely differs).
uint64_t StateHash(const SimEnv& env);

/// Resets `env` to `init_seed` and executes the first `steps` actions of `action_tokens`
/// (56 bins per chunk, VlaPolicy::TokensToActions). Throws std::invalid_argument when the
/// tokens hold fewer than `steps` actions or a bin outside [0, 256).
/// `limits`, when given, clamp every action as the actor did (actor/sim/safety.h).
ReplayOutcome ReplayRollout(SimEnv& env, uint64_t init_seed, const std::vector<int>& action_tokens, int steps,
                            const SafetyLimits* limits = nullptr);

}  // namespace evolve
