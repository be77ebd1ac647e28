// evolve ttt-local: test-time training in one process (the single-process reference loop).
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "coordinator/local_ttt.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "deploy/evolve/ttt_launch.h"
#include "learner/nn/checkpoint.h"
#include "actor/sim/suites.h"

namespace evolve::cli {

int TttLocal(int argc, char** argv) {
  const std::string prog = "evolve ttt-local";
  FlagParser flags(prog, "Test-time training in one process: groups of sampled rollouts scored by the progress critic, GRPO, horizon stages.");
  flags.Add("suite", "", "suite: spatial, object, goal, long", true);
  flags.Add("policy", "", "policy checkpoint to start from (SFT)", true);
  flags.Add("critic", "", "progress critic checkpoint, or several (comma-separated: an ensemble, combined by the --config's critic_ensemble) (not needed with --reward oracle)");
  flags.Add("iterations", "12", "TTT iterations (each: one group per task), [1, 100000]");
  flags.Add("group", "8", "rollouts per group (G), [2, 64]");
  flags.Add("reward", "interval", "interval, interval-start-check, vanilla, uniform-K, binary, or oracle (a baseline only)");
  flags.Add("tau", "0.95", "progress threshold that ends a rollout");
  flags.Add("lr", "0.00003", "Adam learning rate (1e-4 degraded the policy in first runs)");
  flags.Add("temperature", "1.0", "sampling temperature of the rollouts, (0, 10] (1.6, the 7B-VLA default, degraded this policy)");
  flags.Add("epochs", "1", "Adam steps per group, [1, 16]");
  flags.Add("lr-warmup-steps", "0", "the learning rate rises linearly over the first this many Adam steps (0: none)");
  flags.Add("stage-iterations", "4", "iterations per horizon stage (fractions 0.4, 0.7, 1.0)");
  flags.AddSwitch("no-horizon-stages", "every rollout may run to the suite's max steps");
  flags.Add("tasks", "all", "task indices, 'all' or e.g. 0,3,7");
  flags.Add("seed", "0", "seed of init states and sampling");
  flags.Add("config", "", "a run configuration (JSON, as evolve ttt --config takes; its suite must be --suite): its keys set every option and the flags from --iterations to --seed are ignored; the same config gives the same weights as a synchronous evolve ttt");
  flags.Add("out", "", "run directory (metrics.jsonl, checkpoints)", true);
  if (!flags.Parse(argc, argv)) return 0;
  const SuiteSpec& suite = SuiteFlag(flags, prog);
  LocalTttOptions o;
  o.iterations = static_cast<int>(flags.GetInt("iterations", 1, 100000));
  o.group = static_cast<int>(flags.GetInt("group", 2, 64));
  o.reward = flags.Get("reward");
  o.tau = flags.GetDouble("tau", 1e-6, 1.0);
  o.lr = static_cast<float>(flags.GetDouble("lr", 1e-8, 1.0));
  o.temperature = static_cast<float>(flags.GetDouble("temperature", 1e-3, 10.0));
  o.epochs = static_cast<int>(flags.GetInt("epochs", 1, 16));
  o.lr_warmup_steps = static_cast<int>(flags.GetInt("lr-warmup-steps", 0, 100000));
  o.horizon.iterations_per_stage = static_cast<int>(flags.GetInt("stage-iterations", 1, 100000));
  o.horizon.enabled = !flags.Switch("no-horizon-stages");
  o.seed = static_cast<uint64_t>(flags.GetInt("seed", 0, 1LL << 40));
  o.tasks = TaskList(flags.Get("tasks"), suite, prog);
  TttConfig c;  // the defaults unless --config
  if (!flags.Get("config").empty()) {
    try {
      c = TttConfig::FromFile(flags.Get("config"));
    } catch (const std::invalid_argument& e) {
      throw UsageError(prog + ": --config: " + e.what());
    }
    if (c.suite != suite.name)
      throw UsageError(prog + ": --config " + flags.Get("config") + " is for suite '" + c.suite + "', --suite is '" + suite.name + "'");
    o = LocalTttOptions::FromConfig(c);
  }
  if (o.reward != "oracle") {
    try {
      ProgressOptions::FromName(o.reward);
    } catch (const std::invalid_argument& e) {
      throw UsageError(prog + ": --reward: " + e.what() + ", or oracle");
    }
    if (flags.Get("critic").empty()) throw UsageError(prog + ": --critic is required with --reward " + o.reward);
  }
  const std::string out = flags.Get("out");
  if (mkdir(out.c_str(), 0755) != 0 && errno != EEXIST) throw UsageError(prog + ": cannot create run directory " + out);
  CheckOutputPath(out + "/metrics.jsonl", ".jsonl", prog);

  std::string error;
  LoadedPolicy loaded = LoadPolicyFlag(flags.Get("policy"), prog, "policy");
  const VlaPolicy& policy = *loaded.policy;
  const nn::Checkpoint& pck = loaded.checkpoint;
  // One critic, or an ensemble (as evolve ttt's critic workers take it).
  CriticCheckpoints critics_loaded;
  if (o.reward != "oracle") critics_loaded = LoadCriticsFlag(flags.Get("critic"), prog, "critic");
  o.critic_image = ResolveCriticImage(o.critic_image, critics_loaded, policy.config().image, prog);
  const std::vector<EnsembleScorer::Member> critics = critics_loaded.Members();
  nn::Vec params = pck.params;
  LocalTtt ttt(suite, policy, &params, critics, o);
  AttachDemoAnchor(c, policy, &ttt, prog);
  std::ofstream metrics(out + "/metrics.jsonl", std::ios::trunc);
  std::printf("ttt-local %s: reward %s, G %d, %d tasks, %d iterations\n", suite.name.c_str(), o.reward.c_str(), o.group,
              static_cast<int>(o.tasks.size()), o.iterations);
  std::printf("  %4s %5s %7s %8s %11s %8s %6s %10s %9s\n", "iter", "stage", "horizon", "version", "mean reward",
              "rollouts", "groups", "critic", "rollout/s");
  ttt.Run([&](const TttIterationMetrics& m) {
    nlohmann::json line = {{"iteration", m.iteration}, {"stage", m.stage}, {"horizon", m.horizon},
                           {"weight_version", m.weight_version}, {"mean_reward", m.mean_reward},
                           {"critic_calls", m.critic_calls}, {"rollouts", m.rollouts}, {"groups_used", m.groups_used},
                           {"groups_dropped", m.groups_dropped}, {"seconds", m.seconds}};
    metrics << line.dump() << "\n" << std::flush;
    std::printf("  %4d %5d %7d %8lld %11.3f %8d %6d %10ld %9.2f\n", m.iteration, m.stage, m.horizon,
                static_cast<long long>(m.weight_version), m.mean_reward, m.rollouts, m.groups_used, m.critic_calls,
                m.rollouts / m.seconds);
    std::fflush(stdout);
    nlohmann::json meta = {{"kind", "policy"}, {"ttt_iteration", m.iteration}, {"weight_version", m.weight_version},
                           {"reward", o.reward}, {"start", flags.Get("policy")}};
    if (!nn::SaveCheckpoint(out + "/policy_latest.ckpt", {pck.architecture, params, {}, meta.dump()}, &error))
      throw std::runtime_error(error);
    const int done = m.iteration + 1;
    if (c.checkpoint_every > 0 && done % c.checkpoint_every == 0 &&
        !nn::SaveCheckpoint(out + "/" + nn::IterationCheckpointName(done), {pck.architecture, params, {}, meta.dump()}, &error))
      throw std::runtime_error(error);
  });
  std::printf("wrote %s/metrics.jsonl and %s/policy_latest.ckpt (weight version %lld)\n", out.c_str(), out.c_str(),
              static_cast<long long>(ttt.weight_version()));
  return 0;
}

}  // namespace evolve::cli
