#include "actor/sim/safety.h"

#include <cmath>
#include <cstdio>

#include <mujoco/mujoco.h>

namespace evolve {

static_assert(ControlSpec::kMaxDeltaPos == 0.02 && ControlSpec::kMaxDeltaRot == 0.1,
              "SafetyLimits' default per-step maxima are written for these scales");

bool ClampAction(const SafetyLimits& limits, const std::array<double, 3>& ee_pos, Action* action) {
  Action a = *action;
  for (double& x : a)
    if (!std::isfinite(x)) x = 0.0;
  // Per-step translation and rotation: scaled down along their own direction.
  auto limit_norm = [&](int first, double scale, double max) {
    double n2 = 0;
    for (int i = first; i < first + 3; ++i) n2 += (a[i] * scale) * (a[i] * scale);
    const double n = std::sqrt(n2);
    if (n > max && n > 0)
      for (int i = first; i < first + 3; ++i) a[i] *= max / n;
  };
  limit_norm(0, ControlSpec::kMaxDeltaPos, limits.max_translation);
  limit_norm(3, ControlSpec::kMaxDeltaRot, limits.max_rotation);
  // The workspace: no axis commanded past its face; outside it, only back towards it.
  for (int i = 0; i < 3; ++i) {
    const double next = ee_pos[i] + a[i] * ControlSpec::kMaxDeltaPos;
    if (next > limits.workspace_hi[i] && a[i] > 0)
      a[i] = std::max(0.0, (limits.workspace_hi[i] - ee_pos[i]) / ControlSpec::kMaxDeltaPos);
    else if (next < limits.workspace_lo[i] && a[i] < 0)
      a[i] = std::min(0.0, (limits.workspace_lo[i] - ee_pos[i]) / ControlSpec::kMaxDeltaPos);
  }
  bool changed = false;
  for (int i = 0; i < kActionDim; ++i) changed |= !(a[i] == (*action)[i]);
  *action = a;
  return changed;
}

std::string SafetyViolation(const SafetyLimits& limits, const SimEnv& env) {
  const Proprio p = env.GetProprio();
  for (int i = 0; i < 3; ++i) {
    if (p.ee_pos[i] > limits.workspace_hi[i] + limits.workspace_margin ||
        p.ee_pos[i] < limits.workspace_lo[i] - limits.workspace_margin) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), "the grip site left the workspace: axis %c at %.3f m, allowed [%.3f, %.3f]", "xyz"[i],
                    p.ee_pos[i], limits.workspace_lo[i], limits.workspace_hi[i]);
      return buf;
    }
  }
  const mjModel* m = env.model();
  const mjData* d = env.data();
  for (int c = 0; c < d->ncon; ++c) {
    mjtNum f[6];
    mj_contactForce(m, d, c, f);
    if (f[0] > limits.max_contact_force) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), "a contact pushed with %.0f N, the limit is %.0f N", f[0], limits.max_contact_force);
      return buf;
    }
  }
  return "";
}

}  // namespace evolve
