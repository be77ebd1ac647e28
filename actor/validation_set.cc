#include "actor/validation_set.h"

#include <random>
#include <stdexcept>

#include "actor/sim/goal_oracle.h"
#include "actor/sim/hold_still.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/scripted_expert.h"
#include "actor/sim/suites.h"
#include "actor/frame_recorder.h"
#include "actor/policy_rollout.h"
#include "learner/observation.h"

namespace evolve {
namespace {

enum class Perturbation { kNone, kDrop, kWrongTarget, kStall, kPolicy, kWrongObject };

// A finished task stays finished: keep observing the still scene (gripper open) for 32
// more steps, two more checks, as a deployed rollout would until its estimate stops it.
void HoldSuccess(SimEnv& env, FrameRecorder& recorder) {
  HoldStill(env, 32, [&](int) { recorder.Record(env); });
}

// One rollout of the weak policy, sampled, every frame recorded; the oracle labels it. A
// success is held only when `hold_success` says it will be kept (a failure turn drops it).
ValidationRollout RunPolicyEpisode(SimEnv& env, SceneRenderer& renderer, uint64_t init_seed,
                                   const ValidationOptions& o, bool hold_success) {
  env.Reset(init_seed);
  ValidationRollout r;
  r.task = env.task().index;
  r.instruction = env.task().instruction;
  r.image = o.image;
  r.kind = "policy";
  FrameRecorder recorder(renderer, kCriticRenderSize, r.image, &r.agentview, &r.eye_in_hand);
  recorder.Record(env);
  PolicyRollout rollout(*o.policy, env, renderer);
  RolloutOptions ro;
  ro.max_steps = env.task().max_steps;
  ro.greedy = false;
  ro.temperature = o.policy_temperature;
  ro.seed = init_seed ^ 0x5eed;
  rollout.Run(o.policy_params, ro, [&](const SimEnv& e) {
    recorder.Record(e);
    return r.success = TaskSucceeded(e);
  });
  if (r.success && hold_success) HoldSuccess(env, recorder);
  r.final_progress = (r.success ? 1.0 : GoalProgress(env));
  return r;
}

// Runs one (possibly perturbed) expert episode, recording frames.
ValidationRollout RunEpisode(SimEnv& env, SceneRenderer& renderer, uint64_t init_seed, Perturbation kind,
                             std::mt19937_64& rng, int image) {
  env.Reset(init_seed);
  const TaskSpec& task = env.task();
  ScriptedExpert::Options options;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (kind == Perturbation::kWrongTarget) {
    options.plan = task.plan;
    // Every placement lands 12-20 cm off; other skills are left out at random.
    std::vector<Skill> plan;
    for (Skill s : options.plan) {
      if (s.kind == SkillKind::kPickPlace) {
        const double angle = 2 * M_PI * u(rng), r = 0.12 + 0.08 * u(rng);
        s.offset[0] += r * std::cos(angle);
        s.offset[1] += r * std::sin(angle);
        plan.push_back(s);
      } else if (u(rng) < 0.5) {
        plan.push_back(s);
      }
    }
    options.plan = plan;
  }
  if (kind == Perturbation::kWrongObject) {
    // The first skill that has a decoy moves it instead; the rest of the plan as scripted.
    options.plan = task.plan;
    for (Skill& s : options.plan) {
      const std::string decoy = DecoyObject(task, s);
      if (decoy.empty()) continue;
      s.object = decoy;
      break;
    }
  }
  ScriptedExpert expert(env, init_seed ^ 0xc0ffee, options);
  const int fail_at = 15 + static_cast<int>(u(rng) * 0.5 * task.max_steps);
  // Stalls start early enough to come before the expert would finish (about 0.2 max steps).
  const int stall_at = 10 + static_cast<int>(u(rng) * 0.15 * task.max_steps);
  ValidationRollout r;
  r.task = task.index;
  r.instruction = task.instruction;
  r.image = image;
  r.kind = kind == Perturbation::kNone ? "expert" : kind == Perturbation::kDrop ? "drop"
           : kind == Perturbation::kWrongTarget ? "wrong-target" : kind == Perturbation::kWrongObject ? "wrong-object"
                                                                                             : "stall";
  FrameRecorder recorder(renderer, kCriticRenderSize, r.image, &r.agentview, &r.eye_in_hand);
  auto record = [&] { recorder.Record(env); };
  record();
  bool dropped = false;
  for (int t = 0; t < task.max_steps; ++t) {
    Action act = expert.Act();
    if (kind == Perturbation::kStall && t >= stall_at) act = Action{};
    if (kind == Perturbation::kDrop && !dropped && expert.phase_name().rfind("place:", 0) == 0 && t >= fail_at / 3) {
      dropped = true;  // open the gripper mid-carry, then keep following the script
    }
    if (dropped && expert.phase_name() == "place:carry") act[6] = -1;
    if (env.Step(act) == StepStatus::kUnstable) break;
    record();
    if (TaskSucceeded(env)) {
      r.success = true;
      break;
    }
  }
  if (r.success) HoldSuccess(env, recorder);
  r.final_progress = (r.success ? 1.0 : GoalProgress(env));
  return r;
}

}  // namespace

std::vector<ValidationRollout> BuildValidationSet(const SuiteSpec& suite, const ValidationOptions& o,
                                                  const std::function<void(int, int)>& progress) {
  if (o.policy && !o.policy_params) throw std::invalid_argument("validation set: a policy was given without its parameters");
  if (o.policy_successes < 0 || o.policy_successes > o.successes)
    throw std::invalid_argument("validation set: policy successes must be in [0, successes = " +
                                std::to_string(o.successes) + "], got " + std::to_string(o.policy_successes));
  if (o.policy_success_tries < 1)
    throw std::invalid_argument("validation set: policy success tries must be at least 1, got " +
                                std::to_string(o.policy_success_tries));
  if (o.policy_successes > 0 && !o.policy)
    throw std::invalid_argument("validation set: " + std::to_string(o.policy_successes) +
                                " policy successes were asked for without a policy");
  std::vector<ValidationRollout> out;
  const int tasks = static_cast<int>(suite.tasks.size());
  const int total = o.successes + o.failures;
  std::mt19937_64 rng(o.seed);
  uint64_t next_init = 0;
  int failure_turn = 0, turn_tries = 0;
  for (int t = 0; t < tasks; ++t) {
    RecordingScene scene = RecordingScene::Create(suite.tasks[t], kCriticRenderSize);
    SimEnv* env = scene.env.get();
    SceneRenderer* renderer = scene.renderer.get();
    // The failure kinds in turn: without the wrong object (off, or no decoy in this task's
    // scene) they are the published sets' three or four.
    std::vector<Perturbation> kinds = {Perturbation::kDrop, Perturbation::kWrongTarget, Perturbation::kStall};
    if (o.policy) kinds.push_back(Perturbation::kPolicy);
    if (o.wrong_object && HasDecoy(suite.tasks[t])) kinds.push_back(Perturbation::kWrongObject);
    const int want_ok = o.successes / tasks + (t < o.successes % tasks);
    const int want_fail = o.failures / tasks + (t < o.failures % tasks);
    int ok = 0, fail = 0, attempts = 0;
    // First the policy's own successes, from init states of their own turn in the same
    // stream; its failures here are not kept (the failure kinds keep their shares).
    const int want_policy_ok = o.policy_successes / tasks + (t < o.policy_successes % tasks);
    for (int tries = 0; ok < want_policy_ok && tries < o.policy_success_tries * want_policy_ok; ++tries) {
      const uint64_t init = InitSeed(SeedUse::kCritic, o.seed * 100000 + t * 5000 + next_init++);
      ValidationRollout r = RunPolicyEpisode(*env, *renderer, init, o, true);
      if (!r.success) continue;
      ++ok;
      out.push_back(std::move(r));
      if (progress) progress(static_cast<int>(out.size()), total);
    }
    while ((ok < want_ok || fail < want_fail) && attempts < 20 * (want_ok + want_fail) + 20) {
      ++attempts;
      const uint64_t init = InitSeed(SeedUse::kCritic, o.seed * 100000 + t * 5000 + next_init++);
      Perturbation kind = Perturbation::kNone;
      // Failure kinds take turns over the whole set, so each is about equally common; a kind
      // that fails to produce a failure three times in a row gives up its turn.
      if (ok >= want_ok) kind = kinds[failure_turn % kinds.size()];
      // A policy turn wants a failure (ok >= want_ok): its success is dropped, unheld.
      ValidationRollout r = kind == Perturbation::kPolicy ? RunPolicyEpisode(*env, *renderer, init, o, false)
                                                          : RunEpisode(*env, *renderer, init, kind, rng, o.image);
      if (r.success && ok < want_ok) {
        ++ok;
        out.push_back(std::move(r));
      } else if (!r.success && fail < want_fail) {
        ++fail;
        ++failure_turn;
        turn_tries = 0;
        out.push_back(std::move(r));
      } else {
        if (kind != Perturbation::kNone && ++turn_tries >= 3) {
          ++failure_turn;
          turn_tries = 0;
        }
        continue;
      }
      if (progress) progress(static_cast<int>(out.size()), total);
    }
  }
  return out;
}

}  // namespace evolve
