// evolve-coordinator: the plan of a TTT run. Thin main: parse flags, wire the node, run
// every iteration, stop on SIGINT/SIGTERM.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "coordinator/coordinator_node.h"
#include "deploy/cli/process_summary.h"
#include "deploy/cli/role_flags.h"
#include "deploy/cli/stop_signal.h"
#include "deploy/cli/run_main.h"

int main(int argc, char** argv) {
  using namespace evolve;
  FlagParser flags("evolve-coordinator",
                   "The coordinator of a TTT run: horizon stages, rollout jobs to live actors, liveness, metrics.");
  AddRoleFlags(&flags);
  return RunMain("evolve-coordinator", [&]() -> int {
    if (!flags.Parse(argc, argv)) return 0;
    RoleSetup setup;
    if (!SetUpRole(flags, "evolve-coordinator", &setup)) return 0;
    CoordinatorNodeOptions o;
    o.run_id = setup.run_id;
    o.sender = ProcessId("coordinator");
    o.out_dir = setup.out_dir;
    o.config = setup.config;
    InstallStopSignals();
    CoordinatorNode node(setup.lcm.get(), o);
    // A run directory with a coordinator state: this is a restart, continue from it.
    std::string error;
    if (!o.out_dir.empty() && access((o.out_dir + "/coordinator_state.json").c_str(), R_OK) == 0) {
      // Finished, unless it is to go on to more iterations than it did.
      std::ifstream rs(o.out_dir + "/run_state.json");
      const nlohmann::json state = rs ? nlohmann::json::parse(rs, nullptr, false) : nlohmann::json();
      if (state.is_object() && state.value("done", false) && state.value("iterations_done", 0) >= o.config.iterations) {
        std::fprintf(stderr, "evolve-coordinator: the run in %s has finished already\n", o.out_dir.c_str());
        return 0;
      }
      if (!node.Resume(&error)) throw std::runtime_error("cannot resume: " + error);
      std::fprintf(stderr, "evolve-coordinator %s: resuming the run in %s\n", o.sender.c_str(), o.out_dir.c_str());
    }
    std::fprintf(stderr, "evolve-coordinator %s: run %s, suite %s, %d iterations, G %d, reward %s\n",
                 o.sender.c_str(), o.run_id.c_str(), o.config.suite.c_str(), o.config.iterations, o.config.group,
                 o.config.reward.c_str());
    const bool finished = node.Run(StopRequested, [&](const CoordinatorIteration& m) {
      std::fprintf(stderr,
                   "evolve-coordinator: iteration %d stage %d horizon %d version %lld mean reward %.3f rollouts %d "
                   "(%.1f/s) groups %d used %d dropped, %ld reissued\n",
                   m.iteration, m.stage, m.horizon, static_cast<long long>(m.weight_version), m.mean_reward, m.rollouts,
                   m.rollouts / std::max(1e-9, m.seconds), m.groups_used, m.groups_dropped, m.jobs_reissued);
    });
    WriteProcessSummary(setup.out_dir, o.sender, "coordinator", finished, -1, 0, node.Counters());
    // Stopped before the run finished (a signal, a lost learner): not a result to evaluate.
    if (!finished) std::fprintf(stderr, "evolve-coordinator: stopped before the run finished\n");
    return finished ? 0 : 3;
  });
}
