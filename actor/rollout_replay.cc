#include "actor/rollout_replay.h"

#include <cstring>
#include <stdexcept>
#include <string>

#include "actor/sim/goal_oracle.h"
#include "actor/sim/safety.h"
#include "learner/vla_policy.h"

namespace evolve {

uint64_t StateHash(const SimEnv& env) {
  const mjModel* m = env.model();
  const mjData* d = env.data();
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  mix(&d->time, sizeof(d->time));
  mix(d->qpos, sizeof(mjtNum) * m->nq);
  mix(d->qvel, sizeof(mjtNum) * m->nv);
  mix(d->act, sizeof(mjtNum) * m->na);
  mix(d->ctrl, sizeof(mjtNum) * m->nu);
  return h;
}

ReplayOutcome ReplayRollout(SimEnv& env, uint64_t init_seed, const std::vector<int>& tokens, int steps,
                            const SafetyLimits* limits) {
  const int per_chunk = kChunk * kActionDims;
  if (steps < 0 || tokens.size() % per_chunk != 0 ||
      static_cast<size_t>((steps + kChunk - 1) / kChunk) * per_chunk > tokens.size()) {
    throw std::invalid_argument("replay: " + std::to_string(tokens.size()) + " action bins (" +
                                std::to_string(per_chunk) + " per chunk) do not hold " + std::to_string(steps) +
                                " steps");
  }
  for (int t : tokens) {
    if (t < 0 || t >= kBins) throw std::invalid_argument("replay: action bin " + std::to_string(t) + " outside [0, 256)");
  }
  env.Reset(init_seed);
  ReplayOutcome out;
  std::vector<double> actions;
  for (int s = 0; s < steps; ++s) {
    if (s % kChunk == 0) actions = VlaPolicy::TokensToActions(tokens.data() + (s / kChunk) * per_chunk);
    Action a;
    for (int j = 0; j < kActionDims; ++j) a[j] = actions[(s % kChunk) * kActionDims + j];
    if (limits) ClampAction(*limits, env.GetProprio().ee_pos, &a);
    ++out.steps;
    if (env.Step(a) == StepStatus::kUnstable) {
      out.unstable = true;
      break;
    }
    if (!out.success_any && TaskSucceeded(env)) {
      out.success_any = true;
      out.first_success_step = s + 1;
    }
  }
  out.success_end = !out.unstable && TaskSucceeded(env);
  out.final_progress = out.unstable ? 0.0 : GoalProgress(env);
  out.state_hash = StateHash(env);
  return out;
}

}  // namespace evolve
