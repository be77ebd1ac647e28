#pragma once
/// @file
/// SimEnv: one MuJoCo scene of a benchmark task, stepped at 20 Hz control with the
/// 7-number action of DESIGN.md section 4 (delta position, delta rotation, gripper, each in
/// [-1, 1]). Owns its mjModel and mjData. Not thread-safe: one thread per SimEnv; many
/// SimEnvs may run in parallel on different threads.
///
/// Unstable physics (a NaN or a diverging state) never aborts the process: Step() returns
/// kUnstable and the episode is over until the next Reset().

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "actor/sim/physics_options.h"
#include "actor/sim/task_spec.h"

namespace evolve {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// An action: dx, dy, dz, droll, dpitch, dyaw, gripper (-1 open, +1 closed).
using Action = std::array<double, 7>;
inline constexpr int kActionDim = 7;

/// Proprioception, as LIBERO's robomimic datasets store it.
struct Proprio {
  std::array<double, 3> ee_pos;   ///< grip site position, metres, world frame
  std::array<double, 3> ee_ori;   ///< hand orientation as axis-angle, radians
  std::array<double, 2> gripper;  ///< finger slide positions, metres, [0, 0.045]
};

enum class StepStatus { kOk, kUnstable };

/// Per-step limits of the action scaling, and the control rate.
struct ControlSpec {
  static constexpr double kHz = 20.0;
  static constexpr double kMaxDeltaPos = 0.02;  ///< metres per control step at |a| = 1
  static constexpr double kMaxDeltaRot = 0.1;   ///< radians per control step at |a| = 1
};

/// Loads an MJCF document held in memory. Returns null and sets `*error` (the loader's
/// text plus any compiler warning) on failure; a warning is an error here.
MjModelPtr LoadMjcfString(const std::string& xml, std::string* error);

class SimEnv {
 public:
  /// Builds the scene of `task`. Returns null and sets `*error` when the scene does not
  /// compile. `render_size` sizes the offscreen buffer (pixels, square); `physics` the
  /// solver (the defaults: the published figures' settings).
  static std::unique_ptr<SimEnv> Create(const TaskSpec& task, std::string* error,
                                        int render_size = 128, const PhysicsOptions& physics = PhysicsOptions());

  /// Resets to the init state drawn from `init_seed` (see init_states.h for the ranges):
  /// objects jittered about their nominal places, drawers as specified, settled for 0.25 s.
  void Reset(uint64_t init_seed);
  /// Applies one action (values outside [-1, 1] are clipped) for one 50 ms control step.
  StepStatus Step(const Action& action);

  Proprio GetProprio() const;
  int steps() const { return steps_; }
  bool unstable() const { return unstable_; }
  const TaskSpec& task() const { return task_; }
  const mjModel* model() const { return model_.get(); }
  const mjData* data() const { return data_.get(); }

  // Lookups by name; throw std::invalid_argument when the scene has no such element.
  std::array<double, 3> BodyPos(const std::string& body) const;
  std::array<double, 3> SitePos(const std::string& site) const;
  std::array<double, 3> SiteHalf(const std::string& site) const;
  double JointPos(const std::string& joint) const;
  /// Half extents of a free object of the task.
  std::array<double, 3> ObjectHalf(const std::string& object) const;
  bool HasSite(const std::string& site) const;
  /// True when both fingers touch free object `object` (it is held in the grasp).
  bool Grasped(const std::string& object) const;

  // Building states by hand (tests, fault injection); each ends with mj_forward.
  /// Moves free object `object` to `pos` (metres), upright and at rest.
  void SetObjectPosition(const std::string& object, const std::array<double, 3>& pos);
  /// Sets the position of a hinge or slide joint (radians or metres).
  void SetJointPos(const std::string& joint, double value);
  /// Raw simulator state, for fault injection in tests.
  mjData* mutable_data() { return data_.get(); }

  /// Physics substeps per control step.
  int substeps() const { return substeps_; }

 private:
  SimEnv(const TaskSpec& task, MjModelPtr model);
  void PlaceObjects(uint64_t init_seed);
  void UpdateIndicators();
  bool StateIsFinite() const;

  TaskSpec task_;
  MjModelPtr model_;
  MjDataPtr data_;
  int substeps_ = 20;
  int steps_ = 0;
  bool unstable_ = false;
  int hand_body_ = -1, mocap_id_ = -1, grip_site_ = -1;
  int finger_l_qpos_ = -1, finger_r_qpos_ = -1;
  std::map<std::string, std::array<double, 3>> object_half_;
  std::vector<std::pair<int, int>> stove_switch_burner_;  // (qpos address, burner geom)
};

}  // namespace evolve
