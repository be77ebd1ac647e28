#include "critic/validation_set.h"

#include <random>
#include <stdexcept>

#include "actor/goal_oracle.h"
#include "actor/init_states.h"
#include "actor/scene_renderer.h"
#include "actor/scripted_expert.h"
#include "learner/sft_dataset.h"

namespace evolve {
namespace {

constexpr int kRenderSize = 128;

enum class Perturbation { kNone, kDrop, kWrongTarget, kStall };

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
  ScriptedExpert expert(env, init_seed ^ 0xc0ffee, options);
  const int fail_at = 15 + static_cast<int>(u(rng) * 0.5 * task.max_steps);
  ValidationRollout r;
  r.task = task.index;
  r.instruction = task.instruction;
  r.image = image;
  r.kind = kind == Perturbation::kNone ? "expert" : kind == Perturbation::kDrop ? "drop"
           : kind == Perturbation::kWrongTarget ? "wrong-target" : "stall";
  std::vector<uint8_t> a, e, small(image * image * 3);
  auto record = [&] {
    renderer.Render(env.data(), "agentview", &a);
    renderer.Render(env.data(), "eye_in_hand", &e);
    DownsampleImage(a.data(), kRenderSize, image, small.data());
    r.agentview.push_back(small);
    DownsampleImage(e.data(), kRenderSize, image, small.data());
    r.eye_in_hand.push_back(small);
  };
  record();
  bool dropped = false;
  for (int t = 0; t < task.max_steps; ++t) {
    Action act = expert.Act();
    if (kind == Perturbation::kStall && t >= fail_at) act = Action{};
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
  // A finished task stays finished: keep observing the still scene for two more checks,
  // as a deployed rollout would until its estimate stops it.
  if (r.success) {
    Action hold{};
    hold[6] = -1;
    for (int k = 0; k < 32; ++k) {
      env.Step(hold);
      record();
    }
  }
  int holding = 0;
  for (const auto& p : task.goal) holding += PredicateHolds(p, env);
  r.final_progress = r.success ? 1.0 : static_cast<double>(holding) / task.goal.size();
  return r;
}

}  // namespace

std::vector<ValidationRollout> BuildValidationSet(const SuiteSpec& suite, const ValidationOptions& o,
                                                  const std::function<void(int, int)>& progress) {
  std::vector<ValidationRollout> out;
  const int tasks = static_cast<int>(suite.tasks.size());
  const int total = o.successes + o.failures;
  std::mt19937_64 rng(o.seed);
  uint64_t next_init = 0;
  for (int t = 0; t < tasks; ++t) {
    std::string error;
    auto env = SimEnv::Create(suite.tasks[t], &error, kRenderSize);
    if (!env) throw std::runtime_error(error);
    auto renderer = SceneRenderer::Create(env->model(), kRenderSize, &error);
    if (!renderer) throw std::runtime_error(error);
    const int want_ok = o.successes / tasks + (t < o.successes % tasks);
    const int want_fail = o.failures / tasks + (t < o.failures % tasks);
    int ok = 0, fail = 0, attempts = 0;
    while ((ok < want_ok || fail < want_fail) && attempts < 20 * (want_ok + want_fail) + 20) {
      ++attempts;
      const uint64_t init = InitSeed(SeedUse::kCritic, o.seed * 100000 + t * 5000 + next_init++);
      Perturbation kind = Perturbation::kNone;
      if (ok >= want_ok) kind = static_cast<Perturbation>(1 + (fail + attempts) % 3);
      ValidationRollout r = RunEpisode(*env, *renderer, init, kind, rng, o.image);
      if (r.success && ok < want_ok) {
        ++ok;
        out.push_back(std::move(r));
      } else if (!r.success && fail < want_fail) {
        ++fail;
        out.push_back(std::move(r));
      } else {
        continue;
      }
      if (progress) progress(static_cast<int>(out.size()), total);
    }
  }
  return out;
}

}  // namespace evolve
