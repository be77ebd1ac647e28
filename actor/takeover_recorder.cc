#include "actor/takeover_recorder.h"

#include <stdexcept>
#include <string>

#include "actor/sim/goal_oracle.h"

namespace evolve {

TakeoverOutcome RecordTakeoverEpisode(SimEnv& env, SceneRenderer& renderer, PolicyRollout& rollout,
                                      const float* params, uint64_t init_seed, uint64_t expert_seed,
                                      const TakeoverOptions& options, Demo* demo) {
  const TaskSpec& task = env.task();
  if (options.takeover_step < 0 || options.takeover_step >= task.max_steps) {
    throw std::invalid_argument("RecordTakeoverEpisode: takeover step " + std::to_string(options.takeover_step) +
                                " outside [0, " + std::to_string(task.max_steps) + ") for task " + task.name);
  }
  if (options.takeover_step > 0 && options.expert.retries <= 0) {
    throw std::invalid_argument("RecordTakeoverEpisode: an expert taking over at step " +
                                std::to_string(options.takeover_step) +
                                " needs retries > 0 (to skip what the policy finished); got " +
                                std::to_string(options.expert.retries));
  }
  env.Reset(init_seed);
  TakeoverOutcome out;
  if (options.takeover_step > 0) {
    RolloutOptions ro;
    ro.max_steps = options.takeover_step;
    ro.greedy = options.temperature == 0.0f;
    if (!ro.greedy) ro.temperature = options.temperature;
    ro.seed = options.policy_seed;
    const RolloutResult r = rollout.Run(params, ro, [](const SimEnv& e) { return TaskSucceeded(e); });
    out.policy_steps = r.steps;
    out.policy_finished = r.unstable || r.stopped;
    if (out.policy_finished) return out;
  }
  if (demo) StartDemo(task, init_seed, renderer.size(), demo);
  out.expert = ContinueExpertEpisode(env, &renderer, expert_seed, task.max_steps - out.policy_steps, demo,
                                     options.expert);
  return out;
}

}  // namespace evolve
