#pragma once
/// @file
/// Runs the scripted expert for one episode and records it as a Demo: at every control step
/// the observation (both cameras, proprioception) before the action, then the action. The
/// episode ends at the oracle's success or at the task's max steps; only the expert, which
/// is allowed the simulator state, sees the oracle. One thread; the env and renderer must
/// belong to it.

#include <cstdint>

#include "actor/sim/demo_dataset.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/scripted_expert.h"
#include "actor/sim/sim_env.h"

namespace evolve {

struct EpisodeOutcome {
  bool success = false;
  bool unstable = false;
  int steps = 0;
};

/// Resets `env` to `init_seed`, runs the expert seeded with `expert_seed` (with `options`:
/// its noise), and fills `demo` when `renderer` is given (else only the outcome is computed,
/// much faster).
EpisodeOutcome RecordExpertEpisode(SimEnv& env, SceneRenderer* renderer, uint64_t init_seed,
                                   uint64_t expert_seed, Demo* demo,
                                   const ScriptedExpert::Options& options = ScriptedExpert::Options());

/// Clears `demo` and fills its header: the task, `init_seed` and the image size.
void StartDemo(const TaskSpec& task, uint64_t init_seed, int image_size, Demo* demo);

/// Runs a new expert seeded with `expert_seed` from the current state of `env` (no reset)
/// for at most `max_steps` steps, appending its frames to `demo` when `renderer` is given;
/// the caller fills the demo's header. `steps` counts this call's steps only.
EpisodeOutcome ContinueExpertEpisode(SimEnv& env, SceneRenderer* renderer, uint64_t expert_seed, int max_steps,
                                     Demo* demo, const ScriptedExpert::Options& options);

}  // namespace evolve
