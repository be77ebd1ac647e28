#pragma once
/// @file
/// Recovery demonstrations, after DAgger's "visit the learner's states, label them with the
/// expert": the policy runs from an init state for a given number of steps, then the
/// scripted expert takes over from wherever the policy left the scene and finishes the
/// task; only the expert's part is recorded, so the labels are the expert's commands in
/// states the policy itself reaches (a missed grasp, a hover beside the target), which the
/// expert's own demonstrations never visit. The expert retries (ScriptedExpert::Options::
/// retries > 0), so it skips the sub-goals the policy already finished. Offline only; the
/// expert reads the simulator state and the oracle ends the episode, as for every
/// demonstration. One thread; the env, renderer and rollout belong to it.

#include <cstdint>

#include "actor/policy_rollout.h"
#include "actor/sim/demo_dataset.h"
#include "actor/sim/expert_recorder.h"
#include "actor/sim/scripted_expert.h"

namespace evolve {

struct TakeoverOptions {
  /// Policy steps before the expert takes over, [0, the task's max steps).
  int takeover_step = 0;
  /// When > 0, replaces takeover_step: the expert takes over where the policy stalls, the
  /// first step that ends `stall_window` steps in which the hand stayed within a
  /// `stall_reach` box and no goal predicate changed; an episode the policy finishes, or
  /// ends without a stall, records nothing (policy_finished, or no_stall).
  int stall_window = 0;
  double stall_reach = 0.03;  ///< metres, the box's largest side
  /// 0: argmax policy actions; > 0: sampled at this temperature from `policy_seed`.
  float temperature = 0.0f;
  uint64_t policy_seed = 0;
  /// The expert's options; retries must be > 0 when takeover_step > 0.
  ScriptedExpert::Options expert;
};

struct TakeoverOutcome {
  int policy_steps = 0;          ///< steps the policy ran (it stops early on success)
  bool policy_finished = false;  ///< it succeeded or went unstable first: nothing recorded
  bool no_stall = false;         ///< with stall_window: it never stalled: nothing recorded
  EpisodeOutcome expert;         ///< the expert's part (steps counted from the takeover)
};

/// Resets `env` to `init_seed`, runs the policy (`params`, through `rollout`, which must
/// step this env and renderer) for `options.takeover_step` steps, then the expert seeded
/// with `expert_seed` for the rest of the task's steps, recording it into `demo` (whose
/// init_seed is `init_seed`). Throws std::invalid_argument for a takeover step outside
/// [0, max steps), a negative stall window, or a takeover after step 0 with an expert that
/// does not retry.
TakeoverOutcome RecordTakeoverEpisode(SimEnv& env, SceneRenderer& renderer, PolicyRollout& rollout,
                                      const float* params, uint64_t init_seed, uint64_t expert_seed,
                                      const TakeoverOptions& options, Demo* demo);

}  // namespace evolve
