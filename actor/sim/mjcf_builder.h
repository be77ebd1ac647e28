#pragma once
/// @file
/// MjcfBuilder: turns a TaskSpec into a MuJoCo 2.2 MJCF document: the table, the floating
/// parallel-jaw gripper (a free body welded to a mocap body, as Meta-World drives its hand),
/// the fixtures with their joints and sites, the free objects and both cameras. Pure
/// function of its input; thread-safe.
///
/// Names the rest of the code relies on: bodies "hand", "mocap", objects by their spec
/// name; joints "finger_l", "finger_r", "<cabinet>_top_drawer", "<cabinet>_bottom_drawer",
/// "<stove>_switch"; sites "grip" (between the fingertips), "<object>_top",
/// "<fixture>_top", "<fixture>_inside", "<cabinet>_{top,bottom}_drawer_inside",
/// "<cabinet>_{top,bottom}_drawer_handle", "<stove>_switch_tip"; cameras "agentview",
/// "eye_in_hand".

#include <array>
#include <string>

#include "actor/sim/physics_options.h"
#include "actor/sim/task_spec.h"

namespace evolve {

/// Gripper geometry shared by the builder, the environment and the expert.
struct GripperGeometry {
  static constexpr double kMaxOpening = 0.045;  ///< per-finger slide travel, metres
  static constexpr double kFingerHalfThickness = 0.006;
  static constexpr double kTipBelowGrip = 0.012;  ///< fingertip bottom below the grip site
  static constexpr std::array<double, 3> kHome = {0.0, -0.12, 0.28};  ///< grip site at reset
};

/// Half extents / radius of an object: the spec's size, or the kind's default.
/// Returns {x, y, z} half extents of the object's bounding box.
std::array<double, 3> ObjectHalfExtents(const ObjectSpec& object);

/// Builds the MJCF text of `task`, with the offscreen buffer sized for `render_size`
/// pixels (square) and the solver settings of `physics`.
std::string BuildMjcf(const TaskSpec& task, int render_size = 128, const PhysicsOptions& physics = PhysicsOptions());

}  // namespace evolve
