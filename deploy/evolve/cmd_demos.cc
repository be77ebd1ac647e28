// evolve demos: scripted-expert demonstrations in LIBERO's robomimic HDF5 layout.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "actor/sim/expert_recorder.h"
#include "actor/sim/init_states.h"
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
  flags.Add("out", "", "output HDF5 file", true);
  if (!flags.Parse(argc, argv)) return 0;
  const SuiteSpec& suite = SuiteFlag(flags, prog);
  const int per_task = static_cast<int>(flags.GetInt("per-task", 1, 300));
  const int seed = static_cast<int>(flags.GetInt("seed", 0, kMaxSeedFlag));
  const int size = static_cast<int>(flags.GetInt("size", 16, 512));
  const std::vector<int> tasks = TaskList(flags.Get("tasks"), suite, prog);
  ScriptedExpert::Options expert_options;
  expert_options.action_noise = flags.GetDouble("action-noise", 0.0, 1.0);
  const std::string out = flags.Get("out");
  CheckOutputPath(out, ".hdf5", prog);
  const int max_attempts = 3 * per_task + 10;

  nlohmann::json problem = {{"suite", suite.name}, {"domain_name", "evolve_tabletop"}};
  problem["tasks"] = nlohmann::json::array();
  for (int t : tasks)
    problem["tasks"].push_back({{"index", t}, {"name", suite.tasks[t].name},
                                {"language_instruction", suite.tasks[t].instruction},
                                {"max_steps", suite.tasks[t].max_steps}});
  nlohmann::json env_args = {{"control_hz", 20}, {"image_size", size}, {"cameras", {"agentview", "eye_in_hand"}},
                             {"action", "delta ee position (3), delta rotation (3), gripper (1), each in [-1, 1]"},
                             {"seed_block", seed}, {"expert_action_noise", expert_options.action_noise}};
  std::string error;
  auto writer = DemoWriter::Create(out, problem.dump(), env_args.dump(), &error);
  if (!writer) throw std::runtime_error(error);

  struct Row { int task, ok, attempts, unstable; };
  std::vector<Row> rows;
  ProgressBar bar("demos " + suite.name, static_cast<long>(per_task * tasks.size()));
  for (int t : tasks) {
    auto env = SimEnv::Create(suite.tasks[t], &error, size);
    if (!env) throw std::runtime_error(error);
    auto renderer = SceneRenderer::Create(env->model(), size, &error);
    if (!renderer) throw std::runtime_error(error);
    Row row{t, 0, 0, 0};
    Demo demo;
    while (row.ok < per_task && row.attempts < max_attempts) {
      const uint64_t init = InitSeed(SeedUse::kDemo, static_cast<uint64_t>(seed) * 10 * kPerTaskBlock +
                                                         static_cast<uint64_t>(t) * kPerTaskBlock + row.attempts);
      const EpisodeOutcome o = RecordExpertEpisode(*env, renderer.get(), init, init ^ 0x5eedULL, &demo, expert_options);
      ++row.attempts;
      row.unstable += o.unstable;
      if (!o.success) continue;
      writer->Write(demo);
      ++row.ok;
      bar.Add(1, "task " + std::to_string(t));
    }
    rows.push_back(row);
  }
  bar.Finish();
  if (!writer->Close(&error)) throw std::runtime_error(error);

  std::printf("\nexpert success per task (%s):\n  task  success  attempts  unstable  instruction\n", suite.name.c_str());
  int total_ok = 0, total_attempts = 0;
  bool short_of_target = false;
  for (const Row& r : rows) {
    std::printf("  %4d  %6.1f%%  %8d  %8d  %s\n", r.task, 100.0 * r.ok / r.attempts, r.attempts, r.unstable,
                suite.tasks[r.task].instruction.c_str());
    total_ok += r.ok;
    total_attempts += r.attempts;
    short_of_target |= r.ok < per_task;
  }
  std::printf("  all   %6.1f%%  %8d\nwrote %d demonstrations to %s\n", 100.0 * total_ok / total_attempts,
              total_attempts, writer->count(), out.c_str());
  if (short_of_target) {
    std::fprintf(stderr, "evolve demos: warning: some tasks got fewer than %d demonstrations in %d attempts\n",
                 per_task, max_attempts);
  }
  return 0;
}

}  // namespace evolve::cli
