// evolve-actor: runs rollout jobs for a TTT run. Thin main: parse flags, wire the node,
// serve until the run ends or SIGINT/SIGTERM.
#include <algorithm>
#include <cstdio>

#include "actor/actor_node.h"
#include "actor/sim/suites.h"
#include "deploy/cli/process_summary.h"
#include "deploy/cli/role_flags.h"
#include "deploy/cli/stop_signal.h"
#include "deploy/cli/run_main.h"

int main(int argc, char** argv) {
  using namespace evolve;
  FlagParser flags("evolve-actor",
                   "An actor of a TTT run: runs the coordinator's rollout jobs with the learner's newest weights, "
                   "scores them through the critic pool, sends them to the learner.");
  AddRoleFlags(&flags);
  flags.Add("id", "", "actor id (default actor-<host>-<pid>)");
  return RunMain("evolve-actor", [&]() -> int {
    if (!flags.Parse(argc, argv)) return 0;
    RoleSetup setup;
    if (!SetUpRole(flags, "evolve-actor", &setup)) return 0;
    const TttConfig& c = setup.config;
    ActorNodeOptions o;
    o.run_id = setup.run_id;
    o.sender = flags.Get("id").empty() ? ProcessId("actor") : flags.Get("id");
    o.chunk_bytes = c.chunk_bytes;
    o.pace_bytes_per_s = c.pace_mb_per_s * 1e6;
    o.retransmit = {c.retransmit_first_s, 2.0, c.retransmit_max_s};
    o.heartbeat_period_s = c.heartbeat_period_s;
    o.done_checks = c.done_checks;
    o.commit_final = c.commit_final;
    o.reward_peak = c.reward_peak;
    o.peak_truncate = c.peak_truncate;
    o.critic_image = c.critic_image;
    o.greedy_members = c.greedy_members;
    o.sample_window = c.sample_window;
    o.execution = c.ExecutionPerTask();
    o.safety_limits = c.safety_limits;
    o.deadman_s = c.deadman_s;
    o.frames_hz = c.frames_hz;
    o.envs = c.envs_per_actor;
    o.limits = {c.suite, c.tasks, c.reward, c.tau, c.temperature, 0};
    for (const TaskSpec& t : FindSuite(c.suite).tasks) o.limits.max_horizon = std::max(o.limits.max_horizon, t.max_steps);
    if (c.max_horizon > 0) o.limits.max_horizon = std::min(o.limits.max_horizon, c.max_horizon);
    InstallStopSignals();
    ActorNode node(setup.lcm.get(), o);
    std::fprintf(stderr, "evolve-actor %s: serving run %s\n", o.sender.c_str(), o.run_id.c_str());
    const bool finished = node.Run(StopRequested);
    WriteProcessSummary(setup.out_dir, o.sender, "actor", finished, node.weight_version(), node.weight_checksum(),
                        node.Counters());
    std::fprintf(stderr, "evolve-actor %s: %s after %ld jobs, weight version %lld\n", o.sender.c_str(),
                 finished ? "run finished" : "stopped", node.jobs_done(),
                 static_cast<long long>(node.weight_version()));
    return 0;
  });
}
