#pragma once
/// @file
/// Launching a distributed TTT run on this machine (`evolve ttt`, `evolve bench ttt`):
/// the run directory (config.json, logs/), every role as its own process with the same
/// configuration, LCM URL and run id, live progress from metrics.jsonl and the learner's
/// status, and an orderly end: the coordinator finishes, the learner and actors follow,
/// the critic workers are stopped; processes.json records each exit and peak memory.

#include <cstdint>
#include <string>
#include <vector>

#include "coordinator/local_ttt.h"
#include "coordinator/ttt_config.h"
#include "learner/demo_frames.h"
#include "deploy/cli/process_group.h"

namespace evolve::cli {

/// LCM's default group and port, with the receive buffer large payloads need.
inline constexpr char kDefaultRunLcmUrl[] = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=16777216";

struct TttLaunch {
  TttConfig config;
  int actors = 3, critics = 2;
  std::string policy, critic, out, run_id, lcm_url;
  /// Record the run's LCM traffic into out/lcm.log with lcm-logger: the control and status
  /// channels (what `evolve monitor` needs), or every channel of the run with log_all.
  bool log = false, log_all = false;
  /// Continue the run already in `out` (its coordinator state, learner checkpoint and
  /// metrics) instead of starting one; without it a directory holding a run is refused.
  bool resume = false;
  /// No run key: the processes run unauthenticated (they refuse a URL that leaves the host
  /// unless given --insecure, which they then are). Without it, a run with no
  /// $EVOLVE_AUTH_KEY_FILE gets a fresh random key, out/run.key (mode 0600).
  bool insecure = false;
};

struct TttRunResult {
  bool finished = false;
  std::string error;
  long long rollouts = 0;
  double seconds = 0;  ///< from the first job handed out to the last iteration's end (metrics.jsonl)
  int64_t weight_version = -1;
  std::vector<ProcessGroup::Process> processes;
};

/// Creates the run directory and logs/, writes config.json and run.json (the run id);
/// throws UsageError when the directory cannot be written, when it holds a previous run
/// and `launch.resume` is false (naming the directory, what was found and the flag), and
/// when `launch.resume` is true but it holds no run or a run of another id, or the stored
/// config.json differs from `launch.config` in a key other than the iterations,
/// checkpoint_every and the transport's timings (naming each key with both values), or the
/// iterations are fewer than the run has done. A finished run resumed with more iterations
/// is continued: its eval_after.json becomes the kept point's evaluation of its old end
/// (where checkpoint_every divides it) or is removed.
void PrepareRunDirectory(const TttLaunch& launch, const std::string& program);

/// The demonstration anchor's frames of `config` (TttConfig::demo_loss): demo_data's first
/// demo_per_task demonstrations of each task at `image` px, at most demo_frames of their
/// frames. Throws UsageError naming `program` and the key when the file cannot be read.
DemoFrames AnchorFrames(const TttConfig& config, int image, const std::string& program);

/// Gives `ttt` the demonstration anchor of `config` when its demo_loss is > 0 (as the
/// learner of a distributed run of the same config has it); nothing otherwise.
void AttachDemoAnchor(const TttConfig& config, const VlaPolicy& policy, LocalTtt* ttt, const std::string& program);

/// The run id stored in `out` (run.json, else coordinator_state.json); "" when none.
std::string StoredRunId(const std::string& out);

/// Runs the processes to the end (or Ctrl-C). `verbose` draws a progress bar.
TttRunResult RunDistributed(const TttLaunch& launch, bool verbose);

/// A finished run of `iterations` in `run_dir`, to be continued to more: its end's evaluation
/// (eval_after.json) becomes the kept point's (IterationEvalPath; the same weights, kept as
/// policy_iter_NNNN.ckpt) where `checkpoint_every` divides `iterations`, and is removed
/// otherwise, so that the continued run's end is evaluated. "" on success (also when there
/// is none), else why not.
std::string RetireEndEvaluation(const std::string& run_dir, int iterations, int checkpoint_every);

/// Where `evolve ttt` writes its evaluation of the weights kept after `iterations`
/// (TttConfig::checkpoint_every): RUN_DIR/eval_iter_0016.json for 16.
std::string IterationEvalPath(const std::string& run_dir, int iterations);

}  // namespace evolve::cli
