// evolve audit: the offline audit of a test-time-training run (issue 16 section 2). Every
// rollout the learner accepted is replayed in the simulator from its init state and its
// action bins (RUN_DIR/rollouts.jsonl), and only then, offline, the oracle is asked how it
// ended; the table sets the critic's reward against that outcome per iteration.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "actor/rollout_audit.h"
#include "actor/replay_cache.h"
#include "actor/rollout_replay.h"
#include "actor/sim/init_states.h"
#include "actor/sim/suites.h"
#include "coordinator/ttt_config.h"
#include "deploy/cli/progress_bar.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "deploy/evolve/gnuplot.h"
#include "learner/nn/atomic_file.h"
#include "learner/rollout_log.h"

namespace evolve::cli {
namespace {

// `v`, or JSON null where it is NaN (a mean or a share over no rollouts or pairs).
nlohmann::json NumberOrNull(double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); }

// The audit's plot: per iteration, hacking share, missed share, correlation, the within-group
// pairs ranked right, the critic's mean reward and the oracle's success rate.
void Plot(const std::vector<AuditRow>& rows, const std::string& title, const std::string& png) {
  const std::string data = png + ".dat";
  {
    std::ofstream f(data, std::ios::trunc);
    f << "# iteration hacking missed correlation mean_reward oracle_success pair_accuracy reward_of_successes "
         "reward_of_failures (? where none)\n";
    for (const auto& r : rows) {
      if (r.iteration < 0) continue;
      f << r.iteration << " " << r.hacking << " " << r.missed << " " << r.correlation << " " << r.mean_reward << " "
        << r.oracle_success;
      // (pair_accuracy is NaN where no group held both outcomes)
      for (double v : {r.pair_accuracy, r.reward_of_successes, r.reward_of_failures})
        if (std::isnan(v))
          f << " ?";
        else
          f << " " << v;
      f << "\n";
    }
  }
  const std::string partial = PartialPath(png);
  const std::string script =
      PngPreamble(partial, title, 900, 600) +
      "set xlabel 'TTT iteration'\n"
      "set yrange [-0.05:1.05]\nset grid\nset key below maxrows 4\nset datafile missing '?'\n"
      "plot '" + data + "' using 1:2 with linespoints lw 2 title 'reward hacking (critic done, oracle failed)', \\\n"
      "     '' using 1:3 with linespoints lw 2 title 'missed (oracle success, reward < 0.5)', \\\n"
      "     '' using 1:4 with linespoints lw 2 title 'corr(reward, oracle progress)', \\\n"
      "     '' using 1:7 with linespoints lw 2 title 'group pairs ranked as the oracle does', \\\n"
      "     '' using 1:5 with lines dt 2 lw 2 title 'critic mean reward', \\\n"
      "     '' using 1:8 with lines lw 1 title 'mean reward, oracle successes', \\\n"
      "     '' using 1:9 with lines lw 1 title 'mean reward, oracle failures', \\\n"
      "     '' using 1:6 with lines dt 3 lw 2 title 'oracle success rate'\n";
  std::string error;
  if (!RunGnuplot(script, partial, png, &error, {data})) throw std::runtime_error("evolve audit: --plot: " + error);
}

// The per-task plot: a map of tasks (rows) by iterations (columns), each cell coloured by
// the share of that task's sampled rollouts the oracle calls successes and labelled with it
// in percent (a task the run unlearns turns dark from the iteration it began to fall).
void PlotTasks(const std::vector<TaskAuditRow>& rows, const std::string& title, const std::string& png) {
  const std::string data = png + ".dat";
  int64_t last_iteration = 0;
  int last_task = 0;
  bool any = false;
  {
    std::ofstream f(data, std::ios::trunc);
    f << "# iteration task oracle_success rollouts\n";
    for (const auto& r : rows) {
      if (r.iteration < 0) continue;
      any = true;
      last_iteration = std::max(last_iteration, r.iteration);
      last_task = std::max(last_task, r.task);
      f << r.iteration << " " << r.task << " " << r.oracle_success << " " << r.rollouts << "\n";
    }
  }
  if (!any) return;
  const std::string partial = PartialPath(png);
  const std::string script =
      PngPreamble(partial, title, 900, 120 + 36 * (last_task + 1)) +
      "set xlabel 'TTT iteration'\nset ylabel 'task'\n"
      "set xrange [-0.5:" + std::to_string(last_iteration) + ".5]\nset yrange [" + std::to_string(last_task) +
      ".5:-0.5]\nset xtics 1\nset ytics 1\nset cbrange [0:1]\n"
      "set cblabel 'oracle success of the sampled rollouts'\n"
      "set palette defined (0 '#3b0f70', 0.5 '#de4968', 1 '#fcfdbf')\nunset key\n"
      "plot '" + data + "' using 1:2:(0.5):(0.5):3 with boxxyerror fs solid 1.0 noborder lc palette, \\\n"
      "     '' using 1:2:($3 < 0.5 ? sprintf('%.0f', 100 * $3) : '') with labels font 'sans,8' tc rgb 'white', \\\n"
      "     '' using 1:2:($3 >= 0.5 ? sprintf('%.0f', 100 * $3) : '') with labels font 'sans,8' tc rgb 'black'\n";
  std::string error;
  if (!RunGnuplot(script, partial, png, &error, {data})) throw std::runtime_error("evolve audit: --task-plot: " + error);
}

}  // namespace

int Audit(int argc, char** argv) {
  const std::string prog = "evolve audit";
  FlagParser flags(prog,
                   "Replay every rollout of a TTT run in the simulator and set the critic's reward against the "
                   "oracle's outcome, per iteration, and per task its first quarter of iterations against its last (offline: "
                   "the live run never asked the oracle).");
  flags.Add("run", "", "run directory of evolve ttt (holds rollouts.jsonl and config.json)", true);
  flags.Add("json", "", "write the table as JSON (default RUN/audit.json)");
  flags.Add("plot", "", "write a PNG of the table over iterations with gnuplot (default RUN/audit.png)");
  flags.Add("task-plot", "",
            "write a PNG of each task's oracle success over iterations (default RUN/audit_tasks.png)");
  flags.Add("tau", "", "the threshold that ends a rollout as done (default: the run's config)");
  flags.Add("workers", "2", "threads replaying rollouts, [1, 64] (the table is the same for any count)");
  flags.Add("replays", "", "file of the rollouts already replayed, read and appended to, so that an audit cut off or of a "
                           "run continued to more iterations replays only the rest (default RUN/audit_replays.jsonl)");
  flags.AddSwitch("no-replays", "replay every rollout, reading and writing no file of replays");
  if (!flags.Parse(argc, argv)) return 0;
  const std::string run = flags.Get("run");
  const std::string json_path = flags.Get("json").empty() ? run + "/audit.json" : flags.Get("json");
  const std::string plot_path = flags.Get("plot").empty() ? run + "/audit.png" : flags.Get("plot");
  CheckOutputPath(json_path, ".json", prog);
  CheckOutputPath(plot_path, ".png", prog);
  const std::string task_plot_path = flags.Get("task-plot").empty() ? run + "/audit_tasks.png" : flags.Get("task-plot");
  CheckOutputPath(task_plot_path, ".png", prog);
  TttConfig config;
  try {
    config = TttConfig::FromFile(run + "/config.json");
  } catch (const std::exception& e) {
    throw UsageError(prog + ": --run: " + run + " is not a run directory of evolve ttt: " + e.what());
  }
  if (!config.ExecutionPerTask().empty())
    throw UsageError(prog + ": --run: " + run + " executed the policy as \"execution\" says, not in whole chunks: its "
                     "rollouts.jsonl holds one recorded plan per 8 steps, not every plan a replay needs (not built)");
  const double tau = flags.Get("tau").empty() ? config.tau : flags.GetDouble("tau", 1e-6, 1.0);
  std::vector<RolloutLogEntry> entries;
  int torn = 0;
  std::string error;
  if (!RolloutLog::Read(run + "/rollouts.jsonl", &entries, &torn, &error)) throw UsageError(prog + ": --run: " + error);
  if (entries.empty()) throw UsageError(prog + ": --run: " + run + "/rollouts.jsonl holds no rollouts");
  // The replays are independent (each from its own init state, in its own environment), so
  // the workers take them from a shared counter and each writes its own slot: the table is
  // the same for any worker count.
  const int workers = static_cast<int>(flags.GetInt("workers", 1, 64));
  std::vector<AuditedRollout> audited(entries.size());
  std::vector<char> unstable_differs(entries.size(), 0);
  // The rollouts replayed before (an audit cut off, or of the same run before it was
  // continued) are taken from the file of replays; the rest are replayed and added to it.
  ReplayCache cache;
  const bool use_replays = !flags.Switch("no-replays");
  const std::string replays_path = flags.Get("replays").empty() ? run + "/audit_replays.jsonl" : flags.Get("replays");
  if (use_replays && !cache.Open(replays_path, &error)) throw UsageError(prog + ": --replays: " + error);
  std::vector<ReplayOutcome> outcomes(entries.size());
  std::vector<size_t> todo;
  for (size_t i = 0; i < entries.size(); ++i) {
    const ReplayOutcome* known = use_replays ? cache.Find(entries[i]) : nullptr;
    if (known) outcomes[i] = *known;
    else todo.push_back(i);
  }
  if (use_replays)
    std::printf("replays: %zu of %zu rollouts replayed before (%s), %zu to replay\n", entries.size() - todo.size(),
                entries.size(), replays_path.c_str(), todo.size());
  std::atomic<size_t> next{0};
  std::mutex mu;  // scene loading, the file of replays and the bar
  std::exception_ptr failure;
  ProgressBar bar("audit", static_cast<long>(entries.size()), static_cast<long>(entries.size() - todo.size()));
  auto work = [&] {
    std::map<std::pair<std::string, int>, std::unique_ptr<SimEnv>> envs;
    try {
      for (size_t k = next++; k < todo.size(); k = next++) {
        const size_t i = todo[k];
        const RolloutLogEntry& e = entries[i];
        auto& env = envs[{e.suite, e.task}];
        if (!env) {
          std::lock_guard<std::mutex> lock(mu);
          const TaskSpec* task = nullptr;
          try {
            task = &FindTask(e.suite, e.task);
          } catch (const std::exception& ex) {
            throw UsageError(prog + ": --run: job " + std::to_string(e.job_id) + ": " + ex.what());
          }
          std::string create_error;
          env = SimEnv::Create(*task, &create_error);
          if (!env) throw std::runtime_error(create_error);
        }
        // Clamped as the actor did, when the run recorded the limits (an older run had none).
        outcomes[i] = ReplayRollout(*env, static_cast<uint64_t>(e.init_seed), e.action_tokens, e.steps,
                                    e.clamped_actions >= 0 ? &env->task().limits : nullptr);
        std::lock_guard<std::mutex> lock(mu);
        if (use_replays) cache.Append(e, outcomes[i]);
        bar.Add();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!failure) failure = std::current_exception();
      next = todo.size();  // the others stop at their next rollout
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < workers; ++w) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  bar.Finish();
  for (size_t i = 0; i < entries.size(); ++i) {
    const RolloutLogEntry& e = entries[i];
    const ReplayOutcome& out = outcomes[i];
    unstable_differs[i] = out.unstable != e.unstable;
    AuditedRollout& a = audited[i];
    a.iteration = TttIterationOfInitSeed(config.seed, static_cast<uint64_t>(e.init_seed));
    a.staleness = e.learner_version - e.weight_version;
    a.reward = e.reward;
    a.oracle_success = out.success_any;
    a.oracle_success_end = out.success_end;
    a.oracle_progress = out.success_any ? 1.0 : out.final_progress;
    a.steps = e.steps;
    a.clamped_actions = std::max(0, e.clamped_actions);
    a.unsafe = e.unsafe;
    a.group_id = e.group_id;
    a.task = e.task;
  }
  const int unstable_mismatch = static_cast<int>(std::count(unstable_differs.begin(), unstable_differs.end(), 1));
  const std::vector<AuditRow> rows = AuditTable(audited, tau);
  std::printf("audit of %s: %zu rollouts (%d torn line%s skipped), reward mode %s, tau %.2f\n", run.c_str(),
              entries.size(), torn, torn == 1 ? "" : "s", config.reward.c_str(), tau);
  std::printf("%9s %8s %8s %8s %8s %8s %8s %9s %8s %8s %8s %8s %8s %9s %8s %7s\n", "iteration", "rollouts", "reward",
              "r-succ", "r-fail", "oracle", "done", "hacking", "hack-prog", "missed", "undone", "corr", "pairs-ok",
              "staleness", "clamped", "unsafe");
  nlohmann::json table = nlohmann::json::array();
  for (const auto& r : rows) {
    std::printf("%9s %8d %8.3f %8.3f %8.3f %8.3f %8d %9.3f %9.3f %8.3f %8.3f %8.3f %8.3f %9.2f %8ld %7d\n",
                r.iteration < 0 ? "all" : std::to_string(r.iteration).c_str(), r.rollouts, r.mean_reward,
                r.reward_of_successes, r.reward_of_failures, r.oracle_success, r.critic_done, r.hacking,
                r.hacked_progress, r.missed, r.undone, r.correlation, r.pair_accuracy, r.mean_staleness, r.clamped_actions, r.unsafe);
    table.push_back({{"iteration", r.iteration}, {"rollouts", r.rollouts}, {"mean_reward", r.mean_reward},
                     {"oracle_success", r.oracle_success}, {"critic_done", r.critic_done}, {"hacking", r.hacking},
                     {"hacked_progress", r.hacked_progress}, {"missed", r.missed}, {"undone", r.undone},
                     {"missed_undone", r.missed_undone}, {"correlation", r.correlation}, {"ranked_pairs", r.ranked_pairs},
                     // null where no group held both a success and a failure
                     {"pair_accuracy", NumberOrNull(r.pair_accuracy)},
                     // null where the oracle called none a success (or none a failure)
                     {"reward_of_successes", NumberOrNull(r.reward_of_successes)},
                     {"reward_of_failures", NumberOrNull(r.reward_of_failures)},
                     {"mean_staleness", r.mean_staleness}, {"mean_steps", r.mean_steps},
                     {"clamped_actions", r.clamped_actions}, {"unsafe", r.unsafe}});
  }
  // Per task: the oracle's success of the sampled rollouts, iterations across.
  const std::vector<TaskAuditRow> task_rows = AuditByTask(audited);
  std::vector<int64_t> iterations;
  for (const auto& r : rows)
    if (r.iteration >= 0) iterations.push_back(r.iteration);
  std::printf("\noracle success of the sampled rollouts per task (%%), by iteration:\n%4s", "task");
  for (int64_t it : iterations) std::printf(" %4ld", static_cast<long>(it));
  std::printf(" %5s\n", "all");
  nlohmann::json by_task = nlohmann::json::array();
  for (size_t i = 0; i < task_rows.size();) {
    const int task = task_rows[i].task;
    std::printf("%4d", task);
    size_t col = 0;
    for (; i < task_rows.size() && task_rows[i].task == task; ++i) {
      const auto& r = task_rows[i];
      by_task.push_back({{"task", r.task}, {"iteration", r.iteration}, {"rollouts", r.rollouts},
                         {"oracle_success", r.oracle_success}, {"mean_reward", r.mean_reward},
                         {"mean_steps", r.mean_steps}});
      if (r.iteration < 0) {
        for (; col < iterations.size(); ++col) std::printf(" %4s", "-");
        std::printf(" %5.0f", 100 * r.oracle_success);
        continue;
      }
      for (; col < iterations.size() && iterations[col] < r.iteration; ++col) std::printf(" %4s", "-");
      std::printf(" %4.0f", 100 * r.oracle_success);
      ++col;
    }
    std::printf("\n");
  }
  // Per task: the first quarter of the iterations against the last (the critic fooled where
  // the failures' reward rose while the oracle success fell by more than two standard errors).
  const std::vector<TaskTrend> trends = AuditTaskTrends(audited);
  nlohmann::json task_trends = nlohmann::json::array();
  if (!trends.empty()) {
    const TaskTrend& q = trends.front();
    std::printf("\nper task, iterations %ld-%ld against %ld-%ld: oracle success (%%), mean reward, mean reward of the "
                "successes and of the failures (fooled: the failures' reward up, the success down by more than 2 standard "
                "errors)\n%4s %13s %13s %13s %13s\n",
                static_cast<long>(q.first_from), static_cast<long>(q.first_to), static_cast<long>(q.last_from),
                static_cast<long>(q.last_to), "task", "success", "reward", "r-succ", "r-fail");
    // a share in percent or a reward, '-' where there was none
    auto cell = [](double v, bool percent) -> std::string {
      if (std::isnan(v)) return "-";
      char b[16];
      std::snprintf(b, sizeof b, percent ? "%.0f" : "%.2f", percent ? 100 * v : v);
      return b;
    };
    int fooled = 0;
    for (const auto& t : trends) {
      std::printf("%4d %6s->%-6s %6s->%-6s %6s->%-6s %6s->%-6s  %s\n", t.task, cell(t.success_first, true).c_str(),
                  cell(t.success_last, true).c_str(), cell(t.reward_first, false).c_str(),
                  cell(t.reward_last, false).c_str(), cell(t.success_reward_first, false).c_str(),
                  cell(t.success_reward_last, false).c_str(), cell(t.failure_reward_first, false).c_str(),
                  cell(t.failure_reward_last, false).c_str(),
                  t.fooled ? "fooled: its failures rewarded more, fewer successes" : "");
      fooled += t.fooled;
      task_trends.push_back({{"task", t.task}, {"first", {t.first_from, t.first_to}}, {"last", {t.last_from, t.last_to}},
                             {"rollouts_first", t.rollouts_first}, {"rollouts_last", t.rollouts_last},
                             {"success_first", NumberOrNull(t.success_first)},
                             {"success_last", NumberOrNull(t.success_last)},
                             {"reward_first", NumberOrNull(t.reward_first)}, {"reward_last", NumberOrNull(t.reward_last)},
                             {"success_reward_first", NumberOrNull(t.success_reward_first)},
                             {"success_reward_last", NumberOrNull(t.success_reward_last)},
                             {"failure_reward_first", NumberOrNull(t.failure_reward_first)},
                             {"failure_reward_last", NumberOrNull(t.failure_reward_last)},
                             {"success_change_se", NumberOrNull(t.success_change_se)}, {"fooled", t.fooled}});
    }
    std::printf("fooled on %d of %zu tasks\n", fooled, trends.size());
  }
  if (unstable_mismatch) {
    std::printf("warning: %d replays ended unstable where the run did not, or the other way round: the replay "
                "does not match the run for them\n", unstable_mismatch);
  }
  const nlohmann::json out = {{"run", run}, {"reward_mode", config.reward}, {"tau", tau},
                              {"rollouts", entries.size()}, {"torn_lines", torn},
                              {"unstable_mismatch", unstable_mismatch}, {"iterations", table},
                              {"by_task", by_task}, {"task_trends", task_trends}};
  if (!nn::AtomicWriteFile(json_path, out.dump(2) + "\n", &error)) throw std::runtime_error("evolve audit: --json: " + error);
  Plot(rows, "audit of " + run + " (" + config.reward + " reward)", plot_path);
  // Titled by the run's own folders (results/EXPERIMENT/CELL/run: EXPERIMENT/CELL), short enough to fit.
  std::string name = run;
  while (name.size() > 1 && name.back() == '/') name.pop_back();
  if (name.size() > 4 && name.compare(name.size() - 4, 4, "/run") == 0) name.resize(name.size() - 4);
  if (name.rfind("results/", 0) == 0) name = name.substr(8);
  PlotTasks(task_rows, "sampled rollouts per task: " + name, task_plot_path);
  std::printf("wrote %s, %s and %s\n", json_path.c_str(), plot_path.c_str(), task_plot_path.c_str());
  return 0;
}

}  // namespace evolve::cli
