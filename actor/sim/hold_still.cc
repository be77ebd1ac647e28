#include "actor/sim/hold_still.h"

namespace evolve {

bool HoldStill(SimEnv& env, int steps, const std::function<void(int)>& after_step) {
  Action hold{};
  hold[6] = -1;  // open
  for (int k = 1; k <= steps; ++k) {
    if (env.Step(hold) == StepStatus::kUnstable) return false;
    if (after_step) after_step(k);
  }
  return true;
}

}  // namespace evolve
