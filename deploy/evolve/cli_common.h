#pragma once
/// @file
/// Helpers shared by the `evolve` sub-commands: suite/task flag validation, output-path
/// checks and atomic file placement. Stateless.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "actor/sim/physics_options.h"
#include "actor/sim/task_spec.h"
#include "critic/critic_checkpoints.h"
#include "critic/progress_critic.h"
#include "deploy/cli/flag_parser.h"
#include "deploy/cli/progress_bar.h"
#include "learner/nn/checkpoint.h"
#include "learner/vla_policy.h"

namespace evolve::cli {

/// The suite named by --suite, or UsageError listing the accepted names.
const SuiteSpec& SuiteFlag(const FlagParser& flags, const std::string& program);

/// One MuJoCo solver setting as a --physics value names it (PhysicsOptions::Parse: "default"
/// or "key=value,..."), or UsageError with the parser's text of what is accepted.
PhysicsOptions PhysicsFlag(const std::string& text, const std::string& program);

/// Task indices from a "--tasks" list ("all" or "0,3,7"), each checked against the suite and none twice.
std::vector<int> TaskList(const std::string& text, const SuiteSpec& suite, const std::string& program);

/// Throws UsageError unless `path` ends with `extension` and its folder exists and is
/// writable.
void CheckOutputPath(const std::string& path, const std::string& extension, const std::string& program);

/// A temporary name beside `path` keeping its extension ("a/b.png" -> "a/b.partial.png").
std::string PartialPath(const std::string& path);

/// A number as a user would type it as a flag's default ("0.08", not "0.080000").
std::string DefaultText(double value);

/// Splits a comma-separated flag value ("a.hdf5,b.hdf5") into its items.
std::vector<std::string> SplitList(const std::string& text);

/// The `p` quantile (0..1) of `values`, nearest rank; 0 for none.
double Percentile(std::vector<double> values, double p);

/// Optimisation flags shared by the training commands.
struct TrainingFlags {
  int steps, batch, threads;
  float lr;
  uint64_t seed;
};
/// Declares --steps (default `default_steps`; "auto" lets the command choose), --batch,
/// --lr, --threads and --seed.
void AddTrainingFlags(FlagParser* flags, const std::string& default_steps);
/// Reads them back, range-checked (UsageError otherwise); with `auto_steps` (the flags were
/// added with default_steps "auto"), steps "auto" reads as 0, and is refused otherwise.
TrainingFlags ReadTrainingFlags(const FlagParser& flags, bool auto_steps = false);

/// Declares --hidden, --views and --depth, the policy's shape, with VlaPolicyConfig's
/// defaults (`auto_hidden`: --hidden defaults to "auto", the command chooses).
void AddPolicyShapeFlags(FlagParser* flags, bool auto_hidden = false);
/// Reads them back, range-checked (UsageError otherwise); hidden "auto" reads as 0.
/// With `auto_hidden` (as added), hidden "auto" reads as 0; refused otherwise.
VlaPolicyConfig ReadPolicyShapeFlags(const FlagParser& flags, bool auto_hidden = false);

/// A training-progress callback for `bar`: advances it by one step and shows the loss,
/// smoothed (exponential moving average, 0.98), as "<label> <value>".
std::function<void(int, float)> SmoothedLossProgress(ProgressBar* bar, const std::string& label);

/// A policy checkpoint with its network; UsageError naming `flag` when the file is not a
/// policy of this build's architecture.
struct LoadedPolicy {
  std::unique_ptr<VlaPolicy> policy;
  nn::Checkpoint checkpoint;
};
LoadedPolicy LoadPolicyFlag(const std::string& path, const std::string& program, const std::string& flag);
/// The same for a progress-critic checkpoint.
struct LoadedCritic {
  std::unique_ptr<ProgressCritic> critic;
  nn::Checkpoint checkpoint;
};
LoadedCritic LoadCriticFlag(const std::string& path, const std::string& program, const std::string& flag);
/// One critic or an ensemble ("a.ckpt[,b.ckpt,...]", one architecture) from a flag; throws
/// UsageError naming the flag, the path and what was wrong.
CriticCheckpoints LoadCriticsFlag(const std::string& list, const std::string& program, const std::string& flag);
/// TttConfig::critic_image for a run of `policy_image` px policy input with a critic of
/// `critic_image` px input (loaded from `critic_path`): `configured` where it is the
/// critic's size, 0 where it is 0 and the critic's is the policy's, the critic's where it is
/// 0 and the critic's differs; UsageError when it names another size.
int ResolveCriticImage(int configured, int critic_image, const std::string& critic_path, int policy_image,
                       const std::string& program);
/// The same for `critics` (one architecture; `configured` where there are none).
int ResolveCriticImage(int configured, const CriticCheckpoints& critics, int policy_image, const std::string& program);

/// The median wall time of `reps` >= 1 calls of `f`, in seconds (the benchmarks' figure).
/// With `thread_cpu`, the median CPU time of the calling thread over the same calls goes
/// there too: on a machine whose cores other work shares, what the call itself cost (time
/// spent waiting for a core is left out; caches shared with that work are not).
double MedianSeconds(int reps, const std::function<void()>& f, double* thread_cpu = nullptr);

/// Runs `evolve eval` with `args` (after "eval") as a child process of this binary's folder,
/// its output to `log`, and waits for it; throws std::runtime_error "<what> failed, see LOG"
/// when it fails and "interrupted during <what>" when a stop is requested (stop_signal.h).
void RunEvolveEval(const std::vector<std::string>& args, const std::string& log, const std::string& what);

/// Renames `from` onto `to`; throws std::runtime_error on failure.
void MoveIntoPlace(const std::string& from, const std::string& to);

}  // namespace evolve::cli
