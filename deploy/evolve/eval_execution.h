#pragma once
/// @file
/// How `evolve eval` executes a policy when its --ensemble flag is 'auto' (the default): as
/// the checkpoint says. `evolve sft` ends by running its policy on the validation init states
/// (never the evaluation states) in whole chunks, in half chunks and with temporal ensembling
/// at a few decays, and records the best in the checkpoint's metadata:
///   "execution": {"ensemble_decay": D or null, "execute_steps": K, "states": "validation",
///                 "trials_per_task": N, "success": {"off": r, "0": r, "0.5": r, "1": r, "off/4": r},
///                 "tasks": {"<task name>": {"ensemble_decay": D or null, "execute_steps": K,
///                                           "success": {"off": r, ...}}}}
/// The suite's choice is the best over all its tasks; "tasks" (written by `evolve sft
/// --execution-choice task`, the default, with "task_margin") holds what each task runs
/// (ChooseExecutionPerTask), which evolve eval follows for that task. A record without
/// "tasks" runs every task as the suite's choice.
/// A checkpoint without that record runs whole chunks: test-time training's (GRPO trained
/// it through the chunks it sampled, and its gains are measured not to carry over to
/// ensembled execution), SFT checkpoints made before the choice or with it switched off,
/// and hand-made ones. Pure functions; thread-safe.

#include <optional>
#include <string>
#include <vector>

namespace evolve::cli {

/// One way `evolve eval` runs a policy: temporal ensembling at `decay`, planning again after
/// `execute` steps (1: at every step), or whole chunks (`decay` nullopt), `execute` of each
/// chunk's 8 steps executed before planning again (8: the whole chunk).
struct Execution {
  std::optional<double> decay;
  int execute = 8;
  bool operator==(const Execution& o) const { return decay == o.decay && execute == o.execute; }
  bool operator!=(const Execution& o) const { return !(*this == o); }
};

/// The steps a mode plans again after unless told otherwise: 1 when ensembling (every step),
/// else 8 (whole chunks).
int DefaultExecuteSteps(const std::optional<double>& decay);

/// The modes `evolve sft` compares, in order of preference on a tie: whole chunks (the
/// cheapest), ensembling at D = 0, 0.5 and 1 planning at every step, then whole chunks
/// executing 4 of each chunk's 8 steps (added last, so that a tie among the first four goes
/// as it did before it).
const std::vector<Execution>& ExecutionCandidates();

/// Its key in the record and evolve eval's --ensemble word where it plans at the default
/// steps: "off", "0", "0.5", "1"; else with the steps: "off/4", "0.5/2".
std::string ExecutionWord(const Execution& execution);
/// For people: "whole chunks", "whole chunks, 4 of 8 steps", "D = 0.5", "D = 0.5, every 2 steps".
std::string ExecutionText(const Execution& execution);
/// evolve eval's --ensemble word for it: "off" or D ("0.5").
std::string EnsembleWord(const std::optional<double>& decay);

/// Index into `success` (one rate per candidate, in ExecutionCandidates' order) of the best;
/// a tie goes to the earlier. Throws std::invalid_argument for a size other than the candidates'.
size_t ChooseExecution(const std::vector<double>& success);

/// For each task, the index of the candidate it runs: its own best where that beats the
/// suite's choice (`suite`, an index) on it by more than `margin` (a success rate, in [0, 1]),
/// else the suite's choice. `rates[c][t]` is candidate c's success on task t (candidates in
/// ExecutionCandidates' order, every row as long); among a task's best a tie goes to the
/// earlier. `evolve sft` chooses on 50 validation states per task with margin 0; a margin
/// keeps a choice on fewer states from following noise (README, "Each task its own
/// execution", measured on held-out validation states).
/// Throws std::invalid_argument for another shape, a suite index out of range or a margin
/// outside [0, 1].
std::vector<size_t> ChooseExecutionPerTask(const std::vector<std::vector<double>>& rates, size_t suite, double margin);

/// --ensemble auto for a checkpoint with `metadata` (JSON text): the execution its
/// "execution" record names (its "ensemble_decay" and "execute_steps"; a record without
/// "execute_steps", from before the steps were a candidate, plans at the default steps), whole
/// chunks where there is no record.
Execution AutoExecution(const std::string& metadata);
/// True where `metadata` holds an "execution" record (evolve sft made a choice, whatever it chose).
bool HasExecutionRecord(const std::string& metadata);
/// The same for the task named `task`: its own choice where the record has one, else the
/// suite's.
Execution AutoExecution(const std::string& metadata, const std::string& task);

}  // namespace evolve::cli
