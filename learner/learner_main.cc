// evolve-learner: the GRPO learner of a TTT run. Thin main: parse flags, load the start
// policy, wire the node, serve until the run ends or SIGINT/SIGTERM.
#include <unistd.h>

#include <cstdio>

#include "deploy/cli/process_summary.h"
#include "deploy/cli/role_flags.h"
#include "deploy/cli/stop_signal.h"
#include "deploy/cli/run_main.h"
#include "lcmtypes/heartbeat_publisher.h"
#include "learner/demo_anchor.h"
#include "learner/learner_node.h"
#include "learner/nn/checkpoint.h"

int main(int argc, char** argv) {
  using namespace evolve;
  FlagParser flags("evolve-learner",
                   "The learner of a TTT run: gathers rollouts into groups, GRPO updates, broadcasts the weights, "
                   "checkpoints.");
  AddRoleFlags(&flags);
  flags.Add("policy", "", "policy checkpoint to start from (required unless --print-config)");
  return RunMain("evolve-learner", [&]() -> int {
    if (!flags.Parse(argc, argv)) return 0;
    RoleSetup setup;
    if (!SetUpRole(flags, "evolve-learner", &setup)) return 0;
    if (flags.Get("policy").empty()) throw UsageError("evolve-learner: --policy is required");
    nn::Checkpoint ckpt;
    std::string error;
    if (!nn::LoadCheckpoint(flags.Get("policy"), "", &ckpt, &error)) throw UsageError("evolve-learner: --policy: " + error);
    VlaPolicy policy(VlaPolicy::ConfigFromArchitecture(ckpt.architecture));
    if (policy.architecture() != ckpt.architecture || policy.num_params() != ckpt.params.size())
      throw UsageError("evolve-learner: --policy: architecture '" + ckpt.architecture + "' does not match this build");
    const TttConfig& c = setup.config;
    LearnerNodeOptions o;
    o.run_id = setup.run_id;
    o.sender = ProcessId("learner");
    o.out_dir = setup.out_dir;
    o.lr = c.lr;
    o.clip_norm = c.clip_norm;
    o.epochs = c.epochs;
    o.lr_warmup_steps = c.lr_warmup_steps;
    o.advantage_std_floor = c.advantage_std_floor;
    o.advantage_positive_only = c.advantage_positive_only;
    o.kl_beta = c.kl_beta;
    o.trust_region_kl = c.trust_region_kl;
    o.freeze_encoder = c.freeze_encoder;
    o.update_threads = c.update_threads;
    o.max_staleness = c.max_staleness;
    o.synchronous = c.synchronous;
    o.slot_tasks = c.SlotTasks();
    o.refills = c.refills;
    o.groups_per_step = c.groups_per_step;
    o.gradient_surgery = c.gradient_surgery;
    o.checkpoint_every = c.checkpoint_every;
    o.reward_mode = c.reward;
    o.chunk_bytes = c.chunk_bytes;
    o.pace_bytes_per_s = c.pace_mb_per_s * 1e6;
    o.heartbeat_period_s = c.heartbeat_period_s;
    o.status_period_s = c.status_period_s;
    InstallStopSignals();
    LearnerNode node(setup.lcm.get(), policy, ckpt.params, o);
    if (c.demo_loss > 0) {  // the frames evolve ttt wrote for the anchor (no HDF5 here)
      if (o.out_dir.empty())
        throw UsageError("evolve-learner: demo_loss " + std::to_string(c.demo_loss) +
                         " needs --out, the run directory holding demo_anchor.bin");
      DemoFrames frames;
      if (!DemoFrames::Load(o.out_dir + "/demo_anchor.bin", &frames, &error))
        throw UsageError("evolve-learner: demo_loss: " + error);
      node.SetDemoAnchor(std::make_unique<DemoAnchor>(policy, std::move(frames), c.demo_loss, c.demo_batch, c.seed));
    }
    // A run directory with a learner checkpoint: this is a restart, continue from it.
    if (!o.out_dir.empty() && access((o.out_dir + "/policy_latest.ckpt").c_str(), R_OK) == 0) {
      if (!node.Resume(&error)) throw std::runtime_error("cannot resume: " + error);
      std::fprintf(stderr, "evolve-learner %s: resuming at weight version %lld\n", o.sender.c_str(),
                   static_cast<long long>(node.weight_version()));
    }
    std::fprintf(stderr, "evolve-learner %s: serving run %s from %s\n", o.sender.c_str(), o.run_id.c_str(),
                 flags.Get("policy").c_str());
    const bool finished = node.Run(StopRequested);
    WriteProcessSummary(setup.out_dir, o.sender, "learner", finished, node.weight_version(), node.weight_checksum(),
                        node.Counters());
    std::fprintf(stderr, "evolve-learner %s: %s at weight version %lld\n", o.sender.c_str(),
                 finished ? "run finished" : "stopped", static_cast<long long>(node.weight_version()));
    return 0;
  });
}
