// evolve bench ttt: rollout throughput of the distributed system against the single-process
// loop doing the same work (same configuration, seeds, tasks and iterations), as a ratio,
// and each process's peak memory. With a list of actor counts (--actors 1,2,4,8) the
// distributed run is repeated for each, and the curve of rollouts/s against actors is
// printed and, with --plot, drawn (issue 15 section 6); with a list of environment counts
// (--envs 1,4) the same against the environments each actor steps in lockstep (section 3).
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "actor/sim/suites.h"
#include "coordinator/local_ttt.h"
#include "deploy/cli/stop_signal.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "deploy/evolve/gnuplot.h"
#include "deploy/evolve/ttt_launch.h"
#include "learner/nn/checkpoint.h"

namespace evolve::cli {
namespace {

// The control steps of a finished run (its rollouts.jsonl).
long RunSteps(const std::string& run) {
  long steps = 0;
  std::ifstream log(run + "/rollouts.jsonl");
  for (std::string line; std::getline(log, line);) {
    const nlohmann::json r = nlohmann::json::parse(line, nullptr, false);
    if (!r.is_discarded()) steps += r.value("steps", 0);
  }
  return steps;
}

// The profile of a finished run from its processes/*.json: per role, the share of the
// processes' wall time under each TimeShares name (summed over the role's processes), and
// the control steps the actors ran with the seconds they spent in physics.
void PrintProfile(const std::string& run, double run_seconds, double physics_one_core) {
  namespace fs = std::filesystem;
  std::map<std::string, std::map<std::string, double>> seconds;  // role -> name -> s
  std::map<std::string, int> count;
  for (const auto& e : fs::directory_iterator(run + "/processes")) {
    std::ifstream in(e.path());
    const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
    if (s.is_discarded() || !s.contains("counters")) continue;
    const std::string role = s.value("role", "?");
    ++count[role];
    for (const auto& [k, v] : s["counters"].items())
      if (k.rfind("time_", 0) == 0 && v.is_number()) seconds[role][k.substr(5, k.size() - 7)] += v.get<double>();
  }
  const long steps = RunSteps(run);
  std::printf("profile (share of each process's wall time, summed over the processes of a role):\n");
  for (const auto& [role, names] : seconds) {
    const double wall = names.count("wall") ? names.at("wall") : 0;
    if (wall <= 0) continue;
    std::printf("  %-12s x%d:", role.c_str(), count[role]);
    for (const auto& [name, s] : names)
      if (name != "wall" && name != "wait") std::printf(" %s %.1f%%,", name.c_str(), 100 * s / wall);
    std::printf(" waiting %.1f%%\n", 100 * (names.count("wait") ? names.at("wait") : 0) / wall);
  }
  if (steps > 0 && run_seconds > 0) {
    const double end_to_end = steps / run_seconds;
    std::printf("control steps/s: %.0f end to end (%ld steps in %.1f s); physics alone %.0f on one core, measured "
                "before the run; ratio %.2f (target >= 0.8)\n",
                end_to_end, steps, run_seconds, physics_one_core, end_to_end / physics_one_core);
  }
}

// Counts from "3" or "1,2,4,8" for --<flag>: each in [1, max], increasing, at most 8 of them.
std::vector<int> Counts(const std::string& text, const std::string& flag, int max, const std::string& program) {
  std::vector<int> counts;
  const std::string range = "[1, " + std::to_string(max) + "]";
  for (const std::string& item : SplitList(text)) {
    char* end = nullptr;
    const long n = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || n < 1 || n > max)
      throw UsageError(program + ": --" + flag + ": '" + item + "' in '" + text + "' is not a count in " + range);
    if (!counts.empty() && n <= counts.back())
      throw UsageError(program + ": --" + flag + ": counts must increase, got " + text);
    counts.push_back(static_cast<int>(n));
  }
  if (counts.empty() || counts.size() > 8)
    throw UsageError(program + ": --" + flag + ": 1 to 8 counts expected, got '" + text + "'");
  return counts;
}

struct SweepPoint {
  int actors = 0, envs = 1;
  double rollouts_per_s = 0, steps_per_s = 0;
};

// Rollouts/s against actor count, with the single-process loop as a horizontal line.
// `by_envs`: the x axis is the environments per actor, otherwise the actor processes.
void PlotSweep(const std::vector<SweepPoint>& points, bool by_envs, double local_rate, const std::string& title,
               const std::string& png) {
  const std::string data = png + ".dat";
  {
    std::ofstream f(data, std::ios::trunc);
    f << "# " << (by_envs ? "envs_per_actor" : "actors") << " rollouts_per_s control_steps_per_s\n";
    for (const auto& p : points)
      f << (by_envs ? p.envs : p.actors) << " " << p.rollouts_per_s << " " << p.steps_per_s << "\n";
  }
  const std::string partial = PartialPath(png);
  const std::string script =
      PngPreamble(partial, title, 800, 500) +
      "set xlabel '" + std::string(by_envs ? "environments per actor (lockstep)" : "actor processes") +
      "'\nset ylabel 'rollouts/s'\n"
      "set logscale x 2\nset yrange [0:*]\nset grid\nset key bottom right\n"
      "plot '" + data + "' using 1:2 with linespoints lw 2 pt 7 title 'distributed', \\\n"
      "     " + std::to_string(local_rate) + " with lines dt 2 lw 2 title 'one process'\n";
  std::string error;
  if (!RunGnuplot(script, partial, png, &error, {data})) throw std::runtime_error("evolve bench ttt: --plot: " + error);
}

}  // namespace

int BenchTtt(int argc, char** argv) {
  const std::string prog = "evolve bench ttt";
  FlagParser flags(prog,
                   "Rollouts per second of distributed TTT (separate processes over LCM) against the single-process "
                   "loop doing the same work, as a ratio; peak memory of every process.");
  flags.Add("suite", "object", "suite: spatial, object, goal, long");
  flags.Add("policy", "", "policy checkpoint (default: a randomly initialised policy)");
  flags.Add("critic", "", "critic checkpoint (default: a randomly initialised critic)");
  flags.Add("tasks", "0,1,2", "task indices, 'all' or e.g. 0,3,7");
  flags.Add("iterations", "2", "TTT iterations of each run, [1, 1000]");
  flags.Add("actors", "3", "actor processes of the distributed run, [1, 64], or an increasing list (1,2,4,8): one run per count, and the curve");
  flags.Add("envs", "", "environments each actor steps in lockstep (envs_per_actor), [1, 16], or an increasing list (1,4): one run per count, and the curve (default: the config's, 1)");
  flags.Add("critics", "2", "critic worker processes of the distributed run, [1, 16]");
  flags.Add("lcm-url", "udpm://239.255.76.95:7795?ttl=0&recv_buf_size=16777216", "LCM URL of the benchmark");
  flags.Add("config", "", "a run configuration (JSON, as evolve ttt takes) for both runs, e.g. {\"synchronous\": false}; --suite, --tasks and --iterations, when given, override it");
  flags.Add("out", "", "folder for the runs (default: a temporary folder, removed)");
  flags.Add("plot", "", "with a list of actor counts: draw rollouts/s against actors into this PNG (gnuplot)");
  if (!flags.Parse(argc, argv)) return 0;
  const std::vector<int> actor_counts = Counts(flags.Get("actors"), "actors", 64, prog);
  if (!flags.Get("plot").empty()) CheckOutputPath(flags.Get("plot"), ".png", prog);
  TttConfig c;
  if (!flags.Get("config").empty()) {
    try {
      c = TttConfig::FromFile(flags.Get("config"));
    } catch (const std::invalid_argument& e) {
      throw UsageError(prog + ": --config: " + e.what());
    }
  }
  if (flags.Has("suite") || flags.Get("config").empty()) c.suite = SuiteFlag(flags, prog).name;
  if (flags.Has("tasks") || flags.Get("config").empty()) c.tasks = TaskList(flags.Get("tasks"), FindSuite(c.suite), prog);
  if (flags.Has("iterations") || flags.Get("config").empty()) c.iterations = static_cast<int>(flags.GetInt("iterations", 1, 1000));
  const std::vector<int> env_counts =
      flags.Get("envs").empty() ? std::vector<int>{c.envs_per_actor} : Counts(flags.Get("envs"), "envs", 16, prog);
  if (actor_counts.size() > 1 && env_counts.size() > 1)
    throw UsageError(prog + ": one of --actors and --envs may be a list, not both (got " + flags.Get("actors") + " and " +
                     flags.Get("envs") + ")");
  const bool by_envs = env_counts.size() > 1;
  const bool keep = !flags.Get("out").empty();
  const std::string dir =
      keep ? flags.Get("out") : (std::filesystem::temp_directory_path() / ("bench_ttt_" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  // A temporary folder goes however the benchmark ends, an error included.
  struct RemoveAtExit {
    std::string dir;
    ~RemoveAtExit() {
      std::error_code ec;
      if (!dir.empty()) std::filesystem::remove_all(dir, ec);
    }
  } remove_at_exit{keep ? std::string() : dir};

  // The networks: given checkpoints, or random ones (the output bias of a random critic made
  // positive so that rewards vary and groups are used, as with a trained one).
  std::string policy_path = flags.Get("policy"), critic_path = flags.Get("critic"), error;
  if (policy_path.empty()) {
    VlaPolicy p;
    nn::Vec w(p.num_params());
    p.Init(&w, 1);
    policy_path = dir + "/random_policy.ckpt";
    if (!nn::SaveCheckpoint(policy_path, {p.architecture(), w, {}, "{}"}, &error)) throw std::runtime_error(error);
  }
  if (critic_path.empty()) {
    ProgressCritic q;
    nn::Vec w(q.num_params());
    q.Init(&w, 2);
    w[w.size() - 1] = 0.3f;
    critic_path = dir + "/random_critic.ckpt";
    if (!nn::SaveCheckpoint(critic_path, {q.architecture(), w, {}, "{}"}, &error)) throw std::runtime_error(error);
  }
  LoadedPolicy policy = LoadPolicyFlag(policy_path, prog, "policy");
  LoadedCritic critic = LoadCriticFlag(critic_path, prog, "critic");
  // The actors send the critic frames at its own input size.
  c.critic_image =
      ResolveCriticImage(c.critic_image, critic.critic->config().image, critic_path, policy.policy->config().image, prog);
  InstallStopSignals();

  // 1. The single-process loop.
  std::printf("single process: %s, tasks %s, %d iterations, G %d...\n", c.suite.c_str(), flags.Get("tasks").c_str(),
              c.iterations, c.group);
  std::fflush(stdout);
  nn::Vec params = policy.checkpoint.params;
  LocalTtt local(FindSuite(c.suite), *policy.policy, &params, critic.critic.get(), &critic.checkpoint.params,
                 LocalTttOptions::FromConfig(c));
  AttachDemoAnchor(c, *policy.policy, &local, prog);  // the same work as the distributed learner's
  long local_rollouts = 0;
  double local_seconds = 0;
  local.Run([&](const TttIterationMetrics& m) {
    local_rollouts += m.rollouts;
    local_seconds += m.seconds;
  });
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  const double local_rate = local_rollouts / local_seconds;
  std::printf("  %ld rollouts in %.1f s: %.2f rollouts/s, peak memory %.0f MB (one process)\n", local_rollouts,
              local_seconds, local_rate, ru.ru_maxrss / 1024.0);

  // Physics alone, one core, the first task's scene (random actions).
  const double physics_one_core = SimStepsPerSecond(FindSuite(c.suite).tasks.at(c.tasks.empty() ? 0 : c.tasks[0]), 4000, 0, 128);

  // 2. The distributed system, same configuration, once per actor (or environment) count.
  std::vector<SweepPoint> sweep;
  for (const int actors : actor_counts)
    for (const int envs : env_counts) {
      TttLaunch l;
      l.config = c;
      l.config.envs_per_actor = envs;
      l.actors = actors;
      l.critics = static_cast<int>(flags.GetInt("critics", 1, 16));
      l.policy = policy_path;
      l.critic = critic_path;
      const std::string name = "_" + std::to_string(actors) + (by_envs ? "x" + std::to_string(envs) : "");
      l.out = dir + (actor_counts.size() == 1 && !by_envs ? std::string("/distributed") : "/distributed" + name);
      l.run_id = "bench_" + std::to_string(getpid()) + name;
      l.lcm_url = flags.Get("lcm-url");
      PrepareRunDirectory(l, prog);
      std::printf("distributed: %d actors stepping %d environment%s each, %d critic workers, a learner and a "
                  "coordinator...\n",
                  l.actors, envs, envs == 1 ? "" : "s in lockstep", l.critics);
      std::fflush(stdout);
      const TttRunResult r = RunDistributed(l, false);
      if (!r.finished) throw std::runtime_error("the distributed run failed: " + r.error + " (logs in " + l.out + "/logs)");
      if (StopRequested()) return 130;
      const double dist_rate = r.rollouts / r.seconds;
      std::printf("  %lld rollouts in %.1f s: %.2f rollouts/s\n", r.rollouts, r.seconds, dist_rate);
      std::printf("  peak memory per process:");
      double total = 0;
      for (const auto& p : r.processes) {
        std::printf(" %s %.0f MB,", p.name.c_str(), p.peak_rss_kb / 1024.0);
        total += p.peak_rss_kb / 1024.0;
      }
      std::printf(" all %.0f MB\n", total);
      PrintProfile(l.out, r.seconds, physics_one_core);
      std::printf("rollout throughput distributed / single process: %.2fx (target >= 0.8) on %ld cores\n",
                  dist_rate / local_rate, sysconf(_SC_NPROCESSORS_ONLN));
      sweep.push_back({actors, envs, dist_rate, RunSteps(l.out) / r.seconds});
    }
  if (sweep.size() > 1) {
    std::printf("\nrollouts/s against %s (%d critic workers, %ld cores; one process %.2f):\n",
                by_envs ? "environments per actor" : "actor processes", static_cast<int>(flags.GetInt("critics", 1, 16)),
                sysconf(_SC_NPROCESSORS_ONLN), local_rate);
    std::printf("  %6s %6s %12s %16s %14s\n", "actors", "envs", "rollouts/s", "control steps/s", "vs 1st count");
    for (const auto& p : sweep)
      std::printf("  %6d %6d %12.2f %16.0f %13.2fx\n", p.actors, p.envs, p.rollouts_per_s, p.steps_per_s,
                  p.rollouts_per_s / sweep.front().rollouts_per_s);
  }
  if (!flags.Get("plot").empty()) {
    PlotSweep(sweep, by_envs, local_rate,
              "distributed TTT, " + c.suite + ": rollouts/s against " +
                  (by_envs ? "environments per actor" : std::string("actors")) + " (" +
                  std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " cores)",
              flags.Get("plot"));
    std::printf("plot: %s\n", flags.Get("plot").c_str());
  }
  return 0;
}

}  // namespace evolve::cli
