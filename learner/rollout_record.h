#pragma once
/// @file
/// RolloutResult: the record of one policy rollout as it crosses from an actor to the
/// learner (steps taken, how it ended, and, for GRPO, every executed chunk's network input,
/// tokens and log-probabilities). Plain data with no simulator in it: the learner and its
/// wire codec use it without linking MuJoCo. The loop that fills it steps the simulator and
/// lives with the actor (actor/policy_rollout.h). Not thread-safe; copy to share.

#include <cstdint>
#include <string>
#include <vector>

#include "learner/vla_policy.h"

namespace evolve {

struct RolloutResult {
  int steps = 0;
  bool unstable = false;
  bool stopped = false;  ///< the rollout's `stop` returned true
  int clamped_actions = 0;  ///< control steps whose action the safety limits changed
  bool unsafe = false;      ///< ended by a safety limit (the reason in unsafe_reason)
  bool halted = false;      ///< abandoned by an emergency stop (RolloutOptions::halt): never a training sample
  std::string unsafe_reason;
  std::vector<std::vector<uint8_t>> frames;  ///< agentview at every step when recorded
  std::vector<int> chunk_tokens;  ///< 56 tokens per chunk executed
  VlaPolicy::Batch chunks;          ///< one row per chunk when record_chunks
  std::vector<double> chunk_logp;   ///< 56 per chunk, at the sampling temperature
};

}  // namespace evolve
