#include "actor/sim/expert_recorder.h"

#include "actor/sim/goal_oracle.h"

namespace evolve {

void StartDemo(const TaskSpec& task, uint64_t init_seed, int image_size, Demo* demo) {
  *demo = Demo();
  demo->task_index = task.index;
  demo->task_name = task.name;
  demo->instruction = task.instruction;
  demo->init_seed = init_seed;
  demo->image_size = image_size;
}

EpisodeOutcome RecordExpertEpisode(SimEnv& env, SceneRenderer* renderer, uint64_t init_seed,
                                   uint64_t expert_seed, Demo* demo, const ScriptedExpert::Options& options) {
  env.Reset(init_seed);
  const TaskSpec& task = env.task();
  if (demo) StartDemo(task, init_seed, renderer ? renderer->size() : 0, demo);
  return ContinueExpertEpisode(env, renderer, expert_seed, task.max_steps, demo, options);
}

EpisodeOutcome ContinueExpertEpisode(SimEnv& env, SceneRenderer* renderer, uint64_t expert_seed, int max_steps,
                                     Demo* demo, const ScriptedExpert::Options& options) {
  ScriptedExpert expert(env, expert_seed, options);
  EpisodeOutcome out;
  const size_t frame = renderer ? static_cast<size_t>(renderer->size()) * renderer->size() * 3 : 0;
  for (int t = 0; t < max_steps; ++t) {
    const Action a = expert.Act();
    if (demo && renderer) {
      const Proprio p = env.GetProprio();
      demo->agentview.resize(demo->agentview.size() + frame);
      renderer->Render(env.data(), "agentview", demo->agentview.data() + demo->agentview.size() - frame);
      demo->eye_in_hand.resize(demo->eye_in_hand.size() + frame);
      renderer->Render(env.data(), "eye_in_hand", demo->eye_in_hand.data() + demo->eye_in_hand.size() - frame);
      demo->ee_pos.insert(demo->ee_pos.end(), p.ee_pos.begin(), p.ee_pos.end());
      demo->ee_ori.insert(demo->ee_ori.end(), p.ee_ori.begin(), p.ee_ori.end());
      demo->gripper.insert(demo->gripper.end(), p.gripper.begin(), p.gripper.end());
      demo->actions.insert(demo->actions.end(), a.begin(), a.end());
      const Action& c = expert.last_command();
      demo->expert_actions.insert(demo->expert_actions.end(), c.begin(), c.end());
    }
    const StepStatus status = env.Step(a);
    out.steps = t + 1;
    if (status == StepStatus::kUnstable) {
      out.unstable = true;
      break;
    }
    out.success = TaskSucceeded(env);
    if (demo && renderer) {
      demo->rewards.push_back(out.success ? 1.0 : 0.0);
      demo->dones.push_back(out.success ? 1 : 0);
    }
    if (out.success) break;
  }
  if (demo && renderer && out.unstable) {  // keep arrays consistent: drop the last action row
    demo->actions.resize(demo->rewards.size() * 7);
    demo->expert_actions.resize(demo->rewards.size() * 7);
    demo->agentview.resize(demo->rewards.size() * frame);
    demo->eye_in_hand.resize(demo->rewards.size() * frame);
    demo->ee_pos.resize(demo->rewards.size() * 3);
    demo->ee_ori.resize(demo->rewards.size() * 3);
    demo->gripper.resize(demo->rewards.size() * 2);
  }
  return out;
}

}  // namespace evolve
