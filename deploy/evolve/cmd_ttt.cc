// evolve ttt: a distributed test-time-training run on this machine. Starts every role as
// its own process (critic workers, learner, actors, coordinator) over LCM, shows live
// progress, evaluates before and after, and stops everything it started at the end or on
// Ctrl-C.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <thread>

#include "actor/sim/suites.h"
#include "coordinator/ttt_config.h"
#include "critic/progress_estimator.h"
#include "deploy/cli/progress_bar.h"
#include "deploy/cli/stop_signal.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "deploy/evolve/ttt_launch.h"
#include "evolve/learner_status_t.hpp"
#include "lcmtypes/lcm_names.h"
#include "learner/nn/checkpoint.h"

namespace evolve::cli {
namespace {

// Evaluates `policy` on the fixed init states with `evolve eval` (its own processes), executed
// as the run executes it (its configuration's "execution"; whole chunks by default): GRPO
// trains the policy through the plans it samples, so the SFT start and the trained policy
// are measured alike, that way (eval's default would follow the SFT start's own record).
void Evaluate(const std::string& policy, const TttConfig& c, int trials, const std::string& json,
              const std::string& log) {
  std::vector<std::string> args = {"--policy", policy, "--suite", c.suite, "--trials", std::to_string(trials), "--json", json};
  const std::string words = c.ExecutionWords();
  if (words.empty())
    args.insert(args.end(), {"--ensemble", "off"});
  else
    args.insert(args.end(), {"--execution", words});
  RunEvolveEval(args, log, "evaluation");
}

void PrintComparison(const std::string& before, const std::string& after) {
  std::ifstream a(before), b(after);
  const nlohmann::json x = nlohmann::json::parse(a), y = nlohmann::json::parse(b);
  std::printf("\n%-64s %10s %10s\n", "task", "before", "after TTT");
  for (size_t t = 0; t < x["tasks"].size() && t < y["tasks"].size(); ++t)
    std::printf("%-64.64s %9.1f%% %9.1f%%\n", x["tasks"][t]["instruction"].get<std::string>().c_str(),
                100 * x["tasks"][t]["success_rate"].get<double>(), 100 * y["tasks"][t]["success_rate"].get<double>());
  std::printf("%-64s %9.1f%% %9.1f%%\n", ("suite " + x["suite"].get<std::string>()).c_str(),
              100 * x["success_rate"].get<double>(), 100 * y["success_rate"].get<double>());
}

}  // namespace

int Ttt(int argc, char** argv) {
  const std::string prog = "evolve ttt";
  FlagParser flags(prog,
                   "Distributed test-time training on this machine: critic workers, a learner, actors and a "
                   "coordinator as separate processes over LCM; evaluation before and after.");
  flags.Add("suite", "", "suite: spatial, object, goal, long (default: the configuration's)");
  flags.Add("policy", "", "policy checkpoint to start from (SFT)", true);
  flags.Add("critic", "", "progress critic checkpoint, or several (comma-separated: an ensemble, combined by the config's critic_ensemble) (not needed with --reward oracle)");
  flags.Add("actors", "3", "actor processes, [1, 64]");
  flags.Add("critics", "2", "critic worker processes, [1, 16] (0 with --reward oracle)");
  flags.Add("iterations", "", "TTT iterations (default: the configuration's)");
  flags.Add("frames", "", "camera frames per second each actor publishes for `evolve monitor --http` (default: the configuration's, 0)");
  flags.Add("reward", "", "interval, interval-start-check, vanilla, uniform-K, binary, or oracle (a baseline only) (default: the configuration's)");
  flags.Add("tasks", "", "task indices, 'all' or e.g. 0,3,7 (default: the configuration's)");
  flags.Add("config", "", "run configuration, JSON (see evolve-coordinator --print-config)");
  flags.Add("out", "", "run directory", true);
  flags.Add("lcm-url", "", "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default group with a 16 MB receive buffer)");
  flags.Add("run-id", "", "run id (default: ttt_<pid>)");
  flags.Add("trials", "50", "evaluation trials per task, [1, 50]");
  flags.Add("eval-before", "", "evaluation JSON of the start policy to reuse instead of evaluating it again");
  flags.AddSwitch("no-eval", "skip the evaluations before and after");
  flags.AddSwitch("log", "record the run's control and status traffic with lcm-logger into RUN_DIR/lcm.log");
  flags.AddSwitch("log-all", "record every channel of the run (weights and rollouts too: large)");
  flags.AddSwitch("insecure", "no run key: messages unauthenticated (default: a fresh key per run, RUN_DIR/run.key)");
  flags.AddSwitch("resume", "continue the run already in --out (its run id, coordinator state and learner checkpoint) with the configuration it began with; a larger --iterations continues a finished run");
  if (!flags.Parse(argc, argv)) return 0;

  TttLaunch launch;
  try {
    launch.config = flags.Get("config").empty() ? TttConfig() : TttConfig::FromFile(flags.Get("config"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(prog + ": --config: " + e.what());
  }
  TttConfig& c = launch.config;
  if (flags.Has("suite")) c.suite = SuiteFlag(flags, prog).name;
  if (flags.Has("iterations")) c.iterations = static_cast<int>(flags.GetInt("iterations", 1, 100000));
  if (flags.Has("reward")) c.reward = flags.Get("reward");
  if (flags.Has("frames")) c.frames_hz = flags.GetDouble("frames", 0, 30);
  if (flags.Has("tasks")) {
    c.tasks = TaskList(flags.Get("tasks"), FindSuite(c.suite), prog);
    if (static_cast<int>(c.tasks.size()) == static_cast<int>(FindSuite(c.suite).tasks.size())) c.tasks.clear();
  }
  try {
    if (c.reward != "oracle") ProgressOptions::FromName(c.reward);
    c.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(prog + ": " + e.what());
  }
  launch.actors = static_cast<int>(flags.GetInt("actors", 1, 64));
  launch.critics = c.reward == "oracle" ? 0 : static_cast<int>(flags.GetInt("critics", 1, 16));
  launch.policy = flags.Get("policy");
  launch.critic = flags.Get("critic");
  if (c.reward != "oracle" && launch.critic.empty()) throw UsageError(prog + ": --critic is required with --reward " + c.reward);
  const LoadedPolicy start = LoadPolicyFlag(launch.policy, prog, "policy");  // checks it before anything starts
  if (!launch.critic.empty()) {
    // One, or an ensemble; the actors send it frames at its own input size.
    const CriticCheckpoints critics = LoadCriticsFlag(launch.critic, prog, "critic");
    c.critic_image = ResolveCriticImage(c.critic_image, critics, start.policy->config().image, prog);
  }
  launch.out = flags.Get("out");
  launch.resume = flags.Switch("resume");
  launch.insecure = flags.Switch("insecure");
  const std::string stored_id = launch.resume ? StoredRunId(launch.out) : "";
  launch.run_id = !flags.Get("run-id").empty() ? flags.Get("run-id")
                  : !stored_id.empty()         ? stored_id
                                               : "ttt_" + std::to_string(getpid());
  try {
    ValidateRunId(launch.run_id);
  } catch (const std::invalid_argument& e) {
    throw UsageError(prog + ": --run-id: " + e.what());
  }
  launch.lcm_url = ResolveLcmUrl(flags.Get("lcm-url"));
  if (launch.lcm_url.empty()) launch.lcm_url = kDefaultRunLcmUrl;
  launch.log = flags.Switch("log");
  launch.log_all = flags.Switch("log-all");
  const int trials = static_cast<int>(flags.GetInt("trials", 1, 50));
  const bool eval = !flags.Switch("no-eval");
  PrepareRunDirectory(launch, prog);
  InstallStopSignals();

  const std::string before = launch.out + "/eval_before.json", after = launch.out + "/eval_after.json";
  if (eval) {
    if (launch.resume && access(before.c_str(), R_OK) == 0) {
      std::printf("resuming: the start policy's evaluation is in %s\n", before.c_str());
    } else if (!flags.Get("eval-before").empty()) {
      std::ifstream src(flags.Get("eval-before"));
      if (!src) throw UsageError(prog + ": --eval-before: cannot read " + flags.Get("eval-before"));
      std::ofstream dst(before);
      dst << src.rdbuf();
    } else {
      std::printf("evaluating the start policy (%d trials per task)...\n", trials);
      std::fflush(stdout);
      Evaluate(launch.policy, c, trials, before, launch.out + "/logs/eval_before.log");
    }
  }
  std::printf("ttt %s: run %s on %s, %d actors, %d critic workers, %d iterations, G %d, reward %s\n", c.suite.c_str(),
              launch.run_id.c_str(), launch.lcm_url.c_str(), launch.actors, launch.critics, c.iterations, c.group,
              c.reward.c_str());
  std::fflush(stdout);
  const TttRunResult result = RunDistributed(launch, /*verbose=*/true);
  if (!result.finished) {
    std::fprintf(stderr, "%s: %s; logs in %s/logs\n", prog.c_str(), result.error.c_str(), launch.out.c_str());
    return StopRequested() ? 130 : 1;
  }
  std::printf("run finished: %d iterations, %lld rollouts in %.1f s (%.2f rollouts/s), weight version %lld\n",
              c.iterations, static_cast<long long>(result.rollouts), result.seconds, result.rollouts / result.seconds,
              static_cast<long long>(result.weight_version));
  if (eval) {
    // The weights kept part way (checkpoint_every), each measured as the final ones are;
    // before eval_after.json, whose presence says the run and all its evaluations are done.
    for (int k = c.checkpoint_every; c.checkpoint_every > 0 && k < c.iterations; k += c.checkpoint_every) {
      const std::string kept = launch.out + "/" + nn::IterationCheckpointName(k);
      const std::string json = IterationEvalPath(launch.out, k);
      if (access(json.c_str(), R_OK) == 0) continue;  // a resumed run: measured already
      if (access(kept.c_str(), R_OK) != 0) {
        std::fprintf(stderr, "%s: %s is missing: the policy after %d iterations is not evaluated\n", prog.c_str(),
                     kept.c_str(), k);
        continue;
      }
      std::printf("evaluating the policy after %d of %d iterations (%d trials per task)...\n", k, c.iterations, trials);
      std::fflush(stdout);
      Evaluate(kept, c, trials, json, launch.out + "/logs/eval_iter_" + std::to_string(k) + ".log");
    }
    std::printf("evaluating the trained policy (%d trials per task)...\n", trials);
    std::fflush(stdout);
    Evaluate(launch.out + "/policy_latest.ckpt", c, trials, after, launch.out + "/logs/eval_after.log");
    PrintComparison(before, after);
  }
  std::printf("run directory: %s (metrics.jsonl, policy_latest.ckpt, run_state.json, processes.json, logs/)\n",
              launch.out.c_str());
  return 0;
}

}  // namespace evolve::cli
