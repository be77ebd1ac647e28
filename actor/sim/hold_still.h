#pragma once
/// @file
/// How a finished episode is held: the arm commanded still with the gripper open for a
/// number of control steps, so that a critic sees a success as a state that lasts (the
/// experts' demonstrations, the validation set's successes and the critic's own training
/// rollouts are all held this way). One thread: the env's.

#include <functional>

#include "actor/sim/sim_env.h"

namespace evolve {

/// Steps `env` `steps` times with a zero motion command and the gripper open, calling
/// `after_step(k)` after the k-th step (1-based) when given. Stops at unstable physics
/// (before calling `after_step` for that step) and returns false; true otherwise.
bool HoldStill(SimEnv& env, int steps, const std::function<void(int)>& after_step);

}  // namespace evolve
