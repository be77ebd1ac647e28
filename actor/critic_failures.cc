#include "actor/critic_failures.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "actor/frame_recorder.h"
#include "actor/sim/goal_oracle.h"
#include "actor/sim/hold_still.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/scripted_expert.h"
#include "actor/sim/suites.h"

namespace evolve {
namespace {

constexpr uint64_t kFailureFirstIndex = 500000;  // validation sets use indices below this

enum class Kind { kStall, kDrop, kWrongTarget, kSuccess, kWrongObject };
const char* KindName(Kind k) {
  return k == Kind::kStall ? "stall" : k == Kind::kDrop ? "drop" : k == Kind::kWrongTarget ? "wrong-target"
         : k == Kind::kWrongObject ? "wrong-object" : "success";
}

constexpr int kHoldSteps = 32;  // a finished task watched a while longer, as critic-eval and TTT see it

// The unperturbed expert to success, then kHoldSteps of the hand held open and still:
// progress t / (T - 1), then 1. The positive side of the failures' confusable phases (a
// release, a retreat): what tells them apart is where the object is, not where the arm is.
bool RunSuccess(SimEnv& env, SceneRenderer& renderer, uint64_t init, int expert_len, LabelledRollout* r) {
  env.Reset(init);
  ScriptedExpert expert(env, init ^ 0xc0ffee);
  FrameRecorder recorder(renderer, kCriticRenderSize, r->image, &r->agentview, &r->eye_in_hand);
  const double denom = std::max(1, expert_len - 1);
  recorder.Record(env);
  r->progress.push_back(0);
  bool done = false;
  for (int t = 0; t < env.task().max_steps && !done; ++t) {
    if (env.Step(expert.Act()) == StepStatus::kUnstable) return false;
    done = TaskSucceeded(env);
    recorder.Record(env);
    r->progress.push_back(done ? 1.0f : static_cast<float>(std::min(0.999, (t + 1) / denom)));
  }
  if (!done) return false;
  return HoldStill(env, kHoldSteps, [&](int) {
    recorder.Record(env);
    r->progress.push_back(1.0f);
  });
}

// The unperturbed expert's run from `init`: its length when it succeeds, else 0.
int ExpertLength(SimEnv& env, uint64_t init) {
  env.Reset(init);
  ScriptedExpert expert(env, init ^ 0xc0ffee);
  for (int t = 0; t < env.task().max_steps; ++t) {
    if (env.Step(expert.Act()) == StepStatus::kUnstable) return 0;
    if (TaskSucceeded(env)) return t + 1;
  }
  return 0;
}

// One perturbed run of `kind` on skill `k`, every frame recorded with its progress label.
// Returns false when the perturbed run succeeded anyway or the physics went unstable.
bool RunPerturbed(SimEnv& env, SceneRenderer& renderer, uint64_t init, int expert_len, Kind kind, int k,
                  std::mt19937_64& rng, LabelledRollout* r) {
  env.Reset(init);
  const TaskSpec& task = env.task();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ScriptedExpert::Options options;
  if (kind == Kind::kWrongTarget) {
    options.plan = task.plan;
    const double angle = 2 * M_PI * u(rng), radius = 0.12 + 0.08 * u(rng);
    options.plan[k].offset[0] += radius * std::cos(angle);
    options.plan[k].offset[1] += radius * std::sin(angle);
  }
  if (kind == Kind::kWrongObject) {
    options.plan = task.plan;
    options.plan[k].object = DecoyObject(task, task.plan[k]);
    if (options.plan[k].object.empty()) return false;  // nothing of its kind to move instead
  }
  ScriptedExpert expert(env, init ^ 0xc0ffee, options);
  FrameRecorder recorder(renderer, kCriticRenderSize, r->image, &r->agentview, &r->eye_in_hand);
  const double denom = std::max(1, expert_len - 1);
  auto time_progress = [&](int t) { return static_cast<float>(std::min(1.0, t / denom)); };
  const int stall_at = 10 + static_cast<int>(u(rng) * std::max(1.0, 0.8 * expert_len - 10));
  const int stall_len = 30 + static_cast<int>(u(rng) * 50);
  const int carry_steps_before_drop = 2 + static_cast<int>(u(rng) * 14);
  const int tail = 20 + static_cast<int>(u(rng) * 30);  // steps recorded once the failure is complete
  float held = -1;         // the label while the failure lasts (-1: not failing yet)
  float skill_start = 0;   // progress when skill k began
  int carry = 0, end_at = -1;
  bool released = false;
  Action last{};
  recorder.Record(env);
  r->progress.push_back(0);
  for (int t = 0; t < task.max_steps && (end_at < 0 || t < end_at); ++t) {
    Action act = expert.Act();
    if (held >= 0 && kind != Kind::kStall && expert.skill_index() != static_cast<size_t>(k)) break;
    const std::string phase = expert.phase_name();
    const bool in_k = expert.skill_index() == static_cast<size_t>(k);
    if (in_k && held < 0 && phase.rfind("pick:rise", 0) == 0 && skill_start == 0) skill_start = time_progress(t);
    switch (kind) {
      case Kind::kStall:
        if (t >= stall_at) {
          if (held < 0) {
            held = time_progress(t);
            end_at = t + stall_len;
          }
          act = Action{};
          act[6] = last[6];  // the hand keeps its grip: a stall, not a drop
        }
        break;
      case Kind::kDrop:
        if (in_k && phase == "place:carry" && ++carry > carry_steps_before_drop && held < 0) {
          held = skill_start;
          end_at = t + tail + 20;
        }
        if (held >= 0 && in_k) act[6] = -1;
        break;
      case Kind::kWrongTarget:
        if (in_k && phase == "place:carry" && held < 0) held = time_progress(t);
        if (in_k && phase == "place:release" && !released) {
          released = true;
          held = skill_start;
          end_at = t + tail;
        }
        break;
      case Kind::kWrongObject:
        // From the first step of skill k the decoy moves: nothing more is achieved.
        if (in_k && held < 0) held = time_progress(t);
        if (in_k && phase == "place:release" && !released) {
          released = true;
          end_at = t + tail;
        }
        break;
      case Kind::kSuccess:  // made by RunSuccess, never perturbed
        break;
    }
    last = act;
    if (env.Step(act) == StepStatus::kUnstable) return false;
    if (TaskSucceeded(env)) return false;
    recorder.Record(env);
    r->progress.push_back(held >= 0 ? held : time_progress(t + 1));
  }
  return held >= 0;
}

}  // namespace

std::vector<LabelledRollout> BuildCriticFailures(const SuiteSpec& suite, const CriticFailureOptions& o,
                                                 const std::function<void(int, int)>& progress) {
  if (o.per_task < 0 || o.per_task > 1000) {
    throw std::invalid_argument("critic failures: per_task must be in [0, 1000], got " + std::to_string(o.per_task));
  }
  if (o.seed >= 4) throw std::invalid_argument("critic failures: seed must be in [0, 4), got " + std::to_string(o.seed));
  std::vector<LabelledRollout> out;
  const int tasks = static_cast<int>(suite.tasks.size()), total = o.per_task * tasks;
  std::mt19937_64 rng(0x5eedfa11 + o.seed);
  for (int t = 0; t < tasks; ++t) {
    RecordingScene scene = RecordingScene::Create(suite.tasks[t], kCriticRenderSize);
    SimEnv* env = scene.env.get();
    SceneRenderer* renderer = scene.renderer.get();
    const TaskSpec& task = suite.tasks[t];
    std::vector<int> picks;
    for (size_t s = 0; s < task.plan.size(); ++s)
      if (task.plan[s].kind == SkillKind::kPickPlace) picks.push_back(static_cast<int>(s));
    std::vector<Kind> kinds = {Kind::kStall, Kind::kSuccess};
    if (!picks.empty()) kinds = {Kind::kStall, Kind::kDrop, Kind::kWrongTarget, Kind::kSuccess};
    if (o.wrong_object && HasDecoy(task)) kinds.insert(kinds.end() - 1, Kind::kWrongObject);
    int made = 0, turn = 0;
    for (uint64_t n = 0; made < o.per_task && n < 10000 && n < static_cast<uint64_t>(20 * o.per_task + 20); ++n) {
      const uint64_t init = InitSeed(SeedUse::kCritic, kFailureFirstIndex + o.seed * 100000 + t * 10000 + n);
      const int len = ExpertLength(*env, init);
      if (len == 0) continue;
      const Kind kind = kinds[turn % kinds.size()];
      const int k = picks.empty() ? 0 : picks[std::uniform_int_distribution<size_t>(0, picks.size() - 1)(rng)];
      LabelledRollout r;
      r.task = task.index;
      r.instruction = task.instruction;
      r.kind = KindName(kind);
      r.image = o.image;
      const bool made_one = kind == Kind::kSuccess ? RunSuccess(*env, *renderer, init, len, &r)
                                                   : RunPerturbed(*env, *renderer, init, len, kind, k, rng, &r);
      if (!made_one) continue;
      ++turn;
      ++made;
      out.push_back(std::move(r));
      if (progress) progress(static_cast<int>(out.size()), total);
    }
  }
  return out;
}

}  // namespace evolve
