#include "actor/policy_critic_rollouts.h"

#include <stdexcept>
#include <string>

#include "actor/frame_recorder.h"
#include "actor/policy_rollout.h"
#include "actor/sim/goal_oracle.h"
#include "actor/sim/hold_still.h"
#include "actor/sim/init_states.h"
#include "critic/predicate_progress.h"

namespace evolve {
namespace {

constexpr uint64_t kPolicyRolloutFirstIndex = 900000;  // below: validation sets, then perturbed-expert failures

}  // namespace

std::vector<LabelledRollout> BuildPolicyCriticRollouts(const SuiteSpec& suite, const PolicyCriticRolloutOptions& o,
                                                       const std::function<void(int, int)>& progress) {
  if (o.per_task < 0 || o.per_task > 1000) {
    throw std::invalid_argument("policy critic rollouts: per_task must be in [0, 1000], got " + std::to_string(o.per_task));
  }
  if (o.seed >= 4) {
    throw std::invalid_argument("policy critic rollouts: seed must be in [0, 4), got " + std::to_string(o.seed));
  }
  if (o.stride < 1 || o.stride > 64) {
    throw std::invalid_argument("policy critic rollouts: stride must be in [1, 64], got " + std::to_string(o.stride));
  }
  if (!(o.temperature > 0)) {
    throw std::invalid_argument("policy critic rollouts: temperature must be > 0, got " + std::to_string(o.temperature));
  }
  if (o.success_hold < 0 || o.success_hold > 64) {
    throw std::invalid_argument("policy critic rollouts: success_hold must be in [0, 64], got " +
                                std::to_string(o.success_hold));
  }
  if (!o.policy || !o.params) throw std::invalid_argument("policy critic rollouts: no policy or no parameters given");
  std::vector<LabelledRollout> out;
  const int tasks = static_cast<int>(suite.tasks.size()), total = o.per_task * tasks;
  for (int t = 0; t < tasks; ++t) {
    RecordingScene scene = RecordingScene::Create(suite.tasks[t], kCriticRenderSize);
    SimEnv& env = *scene.env;
    const TaskSpec& task = suite.tasks[t];
    for (int n = 0; n < o.per_task; ++n) {
      const uint64_t init = InitSeed(SeedUse::kCritic, kPolicyRolloutFirstIndex + o.seed * 25000 + t * 2000 + n);
      env.Reset(init);
      LabelledRollout r;
      r.task = task.index;
      r.instruction = task.instruction;
      r.image = o.image;
      std::vector<float> fraction;
      FrameRecorder recorder(*scene.renderer, kCriticRenderSize, r.image, &r.agentview, &r.eye_in_hand);
      int step = 0;
      bool success = false;
      auto record = [&](const SimEnv& e) {
        success = TaskSucceeded(e);
        // Every stride-th frame, and the last one (success ends the rollout).
        if (step % o.stride == 0 || success || step == task.max_steps) {
          recorder.Record(e);
          fraction.push_back(success ? 1.0f : static_cast<float>(GoalProgress(e)));
        }
        ++step;
        return success;
      };
      record(env);
      PolicyRollout rollout(*o.policy, env, *scene.renderer);
      RolloutOptions ro;
      ro.max_steps = task.max_steps;
      ro.greedy = false;
      ro.temperature = o.temperature;
      ro.seed = init ^ 0x5eed;
      rollout.Run(o.params, ro, record);
      if (success && o.success_hold > 0) {
        // Finished: the gripper open and still, as the experts' successes are held.
        HoldStill(env, o.success_hold, [&](int k) {
          if (k % o.stride == 0 || k == o.success_hold) {
            recorder.Record(env);
            fraction.push_back(TaskSucceeded(env) ? 1.0f : static_cast<float>(GoalProgress(env)));
          }
        });
      }
      if (fraction.size() < 2) continue;  // unstable at once: nothing to learn from
      r.kind = success ? "policy-success" : "policy-failure";
      r.progress = PredicateProgressLabels(fraction);
      out.push_back(std::move(r));
      if (progress) progress(t * o.per_task + n + 1, total);
    }
  }
  return out;
}

}  // namespace evolve
