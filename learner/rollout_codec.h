#pragma once
/// @file
/// How a finished rollout travels from an actor to the learner: the chunks the policy
/// sampled (network input, proprioception, sampled tokens, their log-probabilities under
/// the sampling weights) with the job's identity, weight version and reward, as a
/// rollout_t. Images are coded losslessly as integers (QuantizeStacked), so the learner's
/// forward pass sees bit-identical inputs and the first GRPO ratio is exactly 1. Decoding
/// validates every size and rejects non-finite numbers, so a malformed message never
/// reaches the optimizer. Pure functions; thread-safe.

#include <string>

#include "evolve/rollout_t.hpp"
#include "learner/rollout_record.h"

namespace evolve {

/// Fills the chunk fields of `msg` from `rollout` (recorded with record_chunks by a policy
/// whose input size is `image`, rendered at `render_size`). The caller sets the identity
/// fields (run, job, group, version, reward).
void EncodeRolloutChunks(const RolloutResult& rollout, int image, int render_size, rollout_t* msg);

/// Rebuilds the chunks of `msg` into `out` (chunks, chunk_tokens, chunk_logp, steps,
/// unstable) for a policy of input size `image`. Returns false with `*error` for any size
/// that disagrees, a token out of range, or a non-finite value.
bool DecodeRolloutChunks(const rollout_t& msg, int image, RolloutResult* out, std::string* error);

}  // namespace evolve
