#pragma once
/// @file
/// SafetyLimits: what exploration may command (issue 18 §4), as plain data in every
/// TaskSpec (no MuJoCo here; actor/sim/safety.h applies them). The actor clamps each
/// sampled action to them before the simulator sees it (ClampAction), and ends a rollout as
/// unsafe, with zero reward, when the hand leaves the workspace or a contact pushes harder
/// than the force limit (SafetyViolation). The
/// defaults never change an action the action space allows inside the workspace: per-step
/// translation and rotation are the action space's own maxima, and the workspace box lies
/// 5 cm outside the region the simulator already keeps its target in, so only exploration
/// that pushes against the edge of the table's workspace is clamped. Plain data.

#include <array>

namespace evolve {

struct SafetyLimits {
  /// The grip site's allowed box, metres, world frame (the table surface is z = 0).
  std::array<double, 3> workspace_lo = {-0.50, -0.43, -0.02};
  std::array<double, 3> workspace_hi = {0.50, 0.45, 0.60};
  /// Largest commanded translation per control step, metres (the norm of the xyz delta).
  double max_translation = 0.02 * 1.7320508075688772;  // ControlSpec::kMaxDeltaPos * sqrt(3)
  /// Largest commanded rotation per control step, radians (the norm of the axis-angle delta).
  double max_rotation = 0.1 * 1.7320508075688772;  // ControlSpec::kMaxDeltaRot * sqrt(3)
  /// Largest normal force of any contact, newtons; above it the rollout ends as unsafe.
  double max_contact_force = 400.0;
  /// How far past the workspace box the grip site may be before the rollout is unsafe
  /// (the hand lags its target and contacts push it), metres.
  double workspace_margin = 0.02;
};

}  // namespace evolve
