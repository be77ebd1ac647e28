// evolve demos: scripted-expert demonstrations in LIBERO's robomimic HDF5 layout.
#include <cstdio>
#include <nlohmann/json.hpp>

#include <random>

#include "actor/sim/expert_recorder.h"
#include "actor/takeover_recorder.h"
#include "actor/sim/init_states.h"
#include "actor/sim/physics_options.h"
#include "actor/sim/suites.h"
#include "deploy/cli/progress_bar.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"

namespace evolve::cli {

namespace {
// Demonstration init seeds: --seed K owns indices [K * 10000, (K + 1) * 10000) of the demo
// range, task t the block of 1000 from K * 10000 + t * 1000.
constexpr int kMaxSeedFlag = 99;
constexpr int kPerTaskBlock = 1000;
// --takeover auto leaves the expert this many steps (a long task's demonstration is
// about 100).
constexpr int kAutoExpertSteps = 150;
// --takeover stall: the steps the hand must stay within 3 cm.
constexpr int kStallWindow = 40;

// What one recording asks for, from the flags.
struct DemoSettings {
  int per_task = 0, seed = 0, size = 0;
  ScriptedExpert::Options expert;
  // Recovery demonstrations (--policy): the policy, and where the expert takes over.
  bool takeover = false, stall = false;
  int takeover_min = 0, takeover_max = -1;  // -1: auto, per task
  float policy_temperature = 0.0f;
  int max_attempts = 0;  // per task
  PhysicsOptions physics;  // the published settings unless --physics
};

// One task's tally.
struct TaskRow {
  int task, ok, attempts, unstable, policy_finished;
};

// Records `s.per_task` successful demonstrations of `spec` (task `t`) into `writer`, or as
// many as `s.max_attempts` attempts give; with a takeover, `loaded` runs first.
TaskRow RecordTask(const TaskSpec& spec, int t, const DemoSettings& s, const LoadedPolicy& loaded, DemoWriter* writer,
                   ProgressBar* bar) {
  std::string error;
  auto env = SimEnv::Create(spec, &error, s.size, s.physics);
  if (!env) throw std::runtime_error(error);
  auto renderer = SceneRenderer::Create(env->model(), s.size, &error);
  if (!renderer) throw std::runtime_error(error);
  std::unique_ptr<PolicyRollout> rollout;
  if (s.takeover) rollout = std::make_unique<PolicyRollout>(*loaded.policy, *env, *renderer);
  TaskRow row{t, 0, 0, 0, 0};
  Demo demo;
  while (row.ok < s.per_task && row.attempts < s.max_attempts) {
    const uint64_t init = InitSeed(SeedUse::kDemo, static_cast<uint64_t>(s.seed) * 10 * kPerTaskBlock +
                                                       static_cast<uint64_t>(t) * kPerTaskBlock + row.attempts);
    EpisodeOutcome o;
    if (s.takeover) {
      // The takeover step and the policy's samples are fixed by the init state. The step is
      // drawn in stall mode too, so that the policy's seed is the same in both modes.
      std::mt19937_64 rng(init ^ 0x7a6e0e5ULL);
      TakeoverOptions to;
      const int last = s.takeover_max >= 0 ? s.takeover_max : std::max(0, spec.max_steps - kAutoExpertSteps);
      const int drawn = std::uniform_int_distribution<int>(s.takeover_min, last)(rng);
      to.takeover_step = s.stall ? 0 : drawn;
      if (s.stall) to.stall_window = kStallWindow;
      to.temperature = s.policy_temperature;
      to.policy_seed = rng();
      to.expert = s.expert;
      const TakeoverOutcome r = RecordTakeoverEpisode(*env, *renderer, *rollout, loaded.checkpoint.params.data(), init,
                                                      init ^ 0x5eedULL, to, &demo);
      ++row.attempts;
      row.policy_finished += r.policy_finished || r.no_stall;
      if (r.policy_finished || r.no_stall) continue;
      o = r.expert;
    } else {
      o = RecordExpertEpisode(*env, renderer.get(), init, init ^ 0x5eedULL, &demo, s.expert);
      ++row.attempts;
    }
    row.unstable += o.unstable;
    if (!o.success) continue;
    writer->Write(demo);
    ++row.ok;
    bar->Add(1, "task " + std::to_string(t));
  }
  return row;
}

// The per-task table; with a takeover, "success" is the expert's over the attempts it took
// over (the policy finished the others itself). Returns true when a task fell short.
bool PrintSummary(const SuiteSpec& suite, const std::vector<TaskRow>& rows, const DemoSettings& s, int written,
                  const std::string& out) {
  std::printf("\nexpert success per task (%s%s):\n  task  success  attempts  unstable%s  instruction\n",
              suite.name.c_str(), s.takeover ? ", after the policy's takeover" : "",
              s.takeover ? (s.stall ? "  done/no stall" : "  policy done") : "");
  int total_ok = 0, total_taken = 0, total_attempts = 0;
  bool short_of_target = false;
  for (const TaskRow& r : rows) {
    const int taken = r.attempts - r.policy_finished;
    std::printf("  %4d  %6.1f%%  %8d  %8d", r.task, taken > 0 ? 100.0 * r.ok / taken : 0.0, r.attempts, r.unstable);
    if (s.takeover) std::printf(s.stall ? "  %14d" : "  %11d", r.policy_finished);
    std::printf("  %s\n", suite.tasks[r.task].instruction.c_str());
    total_ok += r.ok;
    total_taken += taken;
    total_attempts += r.attempts;
    short_of_target |= r.ok < s.per_task;
  }
  std::printf("  all   %6.1f%%  %8d\nwrote %d demonstrations to %s\n",
              total_taken > 0 ? 100.0 * total_ok / total_taken : 0.0, total_attempts, written, out.c_str());
  return short_of_target;
}

}  // namespace

int Demos(int argc, char** argv) {
  const std::string prog = "evolve demos";
  FlagParser flags(prog, "Record scripted-expert demonstrations of a suite (successful episodes only).");
  flags.Add("suite", "", "suite: spatial, object, goal, long", true);
  flags.Add("per-task", "50", "successful demonstrations per task, [1, 300]");
  flags.Add("seed", "0", "demonstration seed block, [0, 99]; disjoint from evaluation states");
  flags.Add("tasks", "all", "task indices, 'all' or e.g. 0,3,7");
  flags.Add("size", "128", "camera image size in pixels, [16, 512]");
  flags.Add("action-noise", DefaultText(ScriptedExpert::Options().action_noise),
            "std of the Gaussian noise on each executed position action, [0, 1] (the labels in expert_actions "
            "are the commands before it)");
  flags.Add("retries", "auto",
            "skill runs the expert may add to retry a sub-goal whose predicate does not hold, [0, 8], or auto "
            "(2 with --policy, else 0: the expert runs its plan once)");
  flags.Add("policy", "",
            "recovery demonstrations: this policy checkpoint runs first and the expert takes over from where it "
            "left the scene (only the expert's part is recorded; attempts the policy finishes are skipped)");
  flags.Add("takeover", "auto", "with --policy: the policy's steps before the takeover, drawn uniformly per attempt "
            "from A:B (0 <= A <= B < the shortest task's max steps), auto (0 to the task's max steps less "
            "150, which leaves the expert time to finish), or stall (where the policy stalls: 40 steps with the "
            "hand inside 3 cm and no sub-goal changing; episodes without one are skipped)");
  flags.Add("policy-temperature", "0", "with --policy: 0 for argmax actions, T in (0, 10] to sample at T");
  flags.Add("out", "", "output HDF5 file", true);
  flags.Add("physics", "default",
            "MuJoCo solver settings, 'key=value,...' over the published ones ('default', every figure), as "
            "`evolve bench sim --physics` compares them; a policy is evaluated at the settings its demonstrations "
            "were recorded with (evolve eval --physics)");
  if (!flags.Parse(argc, argv)) return 0;
  const SuiteSpec& suite = SuiteFlag(flags, prog);
  DemoSettings s;
  s.physics = PhysicsFlag(flags.Get("physics"), prog);
  s.per_task = static_cast<int>(flags.GetInt("per-task", 1, 300));
  s.seed = static_cast<int>(flags.GetInt("seed", 0, kMaxSeedFlag));
  s.size = static_cast<int>(flags.GetInt("size", 16, 512));
  const std::vector<int> tasks = TaskList(flags.Get("tasks"), suite, prog);
  s.expert.action_noise = flags.GetDouble("action-noise", 0.0, 1.0);
  const std::string policy_path = flags.Get("policy");
  s.takeover = !policy_path.empty();
  s.expert.retries = static_cast<int>(flags.GetIntOr("retries", "auto", 0, 8).value_or(s.takeover ? 2 : 0));
  s.stall = s.takeover && flags.Get("takeover") == "stall";
  LoadedPolicy loaded;
  for (const char* f : {"takeover", "policy-temperature"}) {
    if (!s.takeover && flags.Has(f)) throw UsageError(prog + ": --" + f + " needs --policy (it shapes recovery demonstrations)");
  }
  if (s.takeover) {
    const std::string range = flags.Get("takeover");
    char tail = 0;
    int min_steps = suite.max_steps;
    for (int t : tasks) min_steps = std::min(min_steps, suite.tasks[t].max_steps);
    if (range != "auto" && range != "stall" &&
        (std::sscanf(range.c_str(), "%d:%d%c", &s.takeover_min, &s.takeover_max, &tail) != 2 || s.takeover_min < 0 ||
         s.takeover_max < s.takeover_min || s.takeover_max >= min_steps)) {
      throw UsageError(prog + ": --takeover '" + range + "' is not A:B with 0 <= A <= B < " +
                       std::to_string(min_steps) + " (the shortest task's max steps)");
    }
    if (s.expert.retries == 0) {
      throw UsageError(prog + ": --policy needs --retries >= 1 (the expert must skip the sub-goals the policy finished)");
    }
    s.policy_temperature = static_cast<float>(flags.GetDouble("policy-temperature", 0.0, 10.0));
    loaded = LoadPolicyFlag(policy_path, prog, "policy");
  }
  const std::string out = flags.Get("out");
  CheckOutputPath(out, ".hdf5", prog);
  // A policy that often finishes before its takeover leaves attempts without a demonstration.
  s.max_attempts = (s.takeover ? 8 : 3) * s.per_task + 10;

  nlohmann::json problem = {{"suite", suite.name}, {"domain_name", "evolve_tabletop"}};
  problem["tasks"] = nlohmann::json::array();
  for (int t : tasks)
    problem["tasks"].push_back({{"index", t}, {"name", suite.tasks[t].name},
                                {"language_instruction", suite.tasks[t].instruction},
                                {"max_steps", suite.tasks[t].max_steps}});
  nlohmann::json env_args = {{"control_hz", 20}, {"image_size", s.size}, {"cameras", {"agentview", "eye_in_hand"}},
                             {"action", "delta ee position (3), delta rotation (3), gripper (1), each in [-1, 1]"},
                             {"seed_block", s.seed}, {"expert_action_noise", s.expert.action_noise}};
  if (s.expert.retries > 0) env_args["expert_retries"] = s.expert.retries;
  if (s.physics.Name() != PhysicsOptions().Name()) env_args["physics"] = s.physics.Name();  // absent: the published settings
  if (s.takeover) {
    env_args["takeover_policy"] = policy_path;
    if (s.stall) {
      env_args["takeover_steps"] = "stall: " + std::to_string(kStallWindow) + " steps within 3 cm";
    } else if (s.takeover_max < 0) {
      env_args["takeover_steps"] = "0 to max steps - 150";
    } else {
      env_args["takeover_steps"] = {s.takeover_min, s.takeover_max};
    }
    env_args["takeover_policy_temperature"] = s.policy_temperature;
  }
  std::string error;
  auto writer = DemoWriter::Create(out, problem.dump(), env_args.dump(), &error);
  if (!writer) throw std::runtime_error(error);

  std::vector<TaskRow> rows;
  ProgressBar bar("demos " + suite.name, static_cast<long>(s.per_task * tasks.size()));
  for (int t : tasks) rows.push_back(RecordTask(suite.tasks[t], t, s, loaded, writer.get(), &bar));
  bar.Finish();
  if (!writer->Close(&error)) throw std::runtime_error(error);
  if (PrintSummary(suite, rows, s, writer->count(), out)) {
    std::fprintf(stderr, "evolve demos: warning: some tasks got fewer than %d demonstrations in %d attempts\n",
                 s.per_task, s.max_attempts);
  }
  return 0;
}

}  // namespace evolve::cli
