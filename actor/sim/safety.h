#pragma once
/// @file
/// Applying SafetyLimits (safety_limits.h) to the simulator: clamping a sampled action
/// before it is stepped, and telling when a state is unsafe. Stateless functions; any
/// thread (one SimEnv per thread).

#include <array>
#include <string>

#include "actor/sim/safety_limits.h"
#include "actor/sim/sim_env.h"

namespace evolve {

/// Clamps `action` (the simulator's units: [-1, 1] per dimension, ControlSpec scales) so
/// that the commanded translation and rotation stay within the limits and the grip site,
/// at `ee_pos`, is not commanded out of the workspace box (outside it, only motion back is
/// allowed). A non-finite component becomes 0. Returns true when anything changed; an
/// action within all limits is returned bit for bit.
bool ClampAction(const SafetyLimits& limits, const std::array<double, 3>& ee_pos, Action* action);

/// Why the state of `env` breaks the limits ("" when it does not): the grip site more than
/// workspace_margin outside the box, or a contact's normal force above max_contact_force.
std::string SafetyViolation(const SafetyLimits& limits, const SimEnv& env);

}  // namespace evolve
