#include "actor/takeover_recorder.h"

#include <algorithm>
#include <array>
#include <deque>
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
  if (options.stall_window < 0 || options.stall_window >= task.max_steps) {
    throw std::invalid_argument("RecordTakeoverEpisode: stall window " + std::to_string(options.stall_window) +
                                " outside [0, " + std::to_string(task.max_steps) + ") for task " + task.name);
  }
  if ((options.takeover_step > 0 || options.stall_window > 0) && options.expert.retries <= 0) {
    throw std::invalid_argument("RecordTakeoverEpisode: an expert taking over at step " +
                                std::to_string(options.takeover_step) +
                                " needs retries > 0 (to skip what the policy finished); got " +
                                std::to_string(options.expert.retries));
  }
  env.Reset(init_seed);
  TakeoverOutcome out;
  if (options.takeover_step > 0 || options.stall_window > 0) {
    RolloutOptions ro;
    ro.max_steps = options.stall_window > 0 ? task.max_steps : options.takeover_step;
    ro.greedy = options.temperature == 0.0f;
    if (!ro.greedy) ro.temperature = options.temperature;
    ro.seed = options.policy_seed;
    // The hand's positions over the last stall_window steps, and for how many steps the
    // goal predicates have held as they hold now.
    const unsigned all = (1u << task.goal.size()) - 1;
    std::deque<std::array<double, 3>> hand;
    unsigned last_mask = 0;
    int unchanged = 0;
    bool stalled = false, success = false;
    const RolloutResult r = rollout.Run(params, ro, [&](const SimEnv& e) {
      const unsigned mask = GoalHeldMask(e);  // each predicate evaluated once per step
      if ((success = !e.unstable() && mask == all)) return true;  // TaskSucceeded
      if (options.stall_window == 0) return false;
      unchanged = mask == last_mask && !hand.empty() ? unchanged + 1 : 1;
      last_mask = mask;
      hand.push_back(e.GetProprio().ee_pos);
      if (static_cast<int>(hand.size()) > options.stall_window) hand.pop_front();
      if (static_cast<int>(hand.size()) < options.stall_window) return false;
      double reach = 0;
      for (int i = 0; i < 3; ++i) {
        const auto [lo, hi] = std::minmax_element(hand.begin(), hand.end(),
                                                  [i](const auto& a, const auto& b) { return a[i] < b[i]; });
        reach = std::max(reach, (*hi)[i] - (*lo)[i]);
      }
      stalled = reach < options.stall_reach && unchanged >= options.stall_window;
      return stalled;
    });
    out.policy_steps = r.steps;
    out.policy_finished = r.unstable || success;
    out.no_stall = options.stall_window > 0 && !out.policy_finished && !stalled;
    if (out.policy_finished || out.no_stall || out.policy_steps >= task.max_steps) return out;
  }
  if (demo) StartDemo(task, init_seed, renderer.size(), demo);
  out.expert = ContinueExpertEpisode(env, &renderer, expert_seed, task.max_steps - out.policy_steps, demo,
                                     options.expert);
  return out;
}

}  // namespace evolve
