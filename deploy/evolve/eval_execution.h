#pragma once
/// @file
/// How `evolve eval` executes a policy when its --ensemble flag is 'auto' (the default): as
/// the checkpoint says. `evolve sft` ends by running its policy on the validation init states
/// (never the evaluation states) in whole chunks and with temporal ensembling at a few
/// decays, and records the best in the checkpoint's metadata:
///   "execution": {"ensemble_decay": D or null, "states": "validation", "trials_per_task": N,
///                 "success": {"off": r, "0": r, "0.5": r, "1": r},
///                 "tasks": {"<task name>": {"ensemble_decay": D or null, "success": {"off": r, ...}}}}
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

/// The modes `evolve sft` compares, in order of preference on a tie (cheapest first):
/// whole chunks (nullopt), then ensembling at D = 0, 0.5 and 1.
const std::vector<std::optional<double>>& ExecutionCandidates();

/// "off" for whole chunks, else D as evolve eval's --ensemble takes it ("0.5").
std::string ExecutionWord(const std::optional<double>& decay);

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

/// --ensemble auto for a checkpoint with `metadata` (JSON text): the decay its "execution"
/// record names, nullopt (whole chunks) where it names none or there is no record.
std::optional<double> AutoEnsembleDecay(const std::string& metadata);
/// True where `metadata` holds an "execution" record (evolve sft made a choice, whatever it chose).
bool HasExecutionRecord(const std::string& metadata);
/// The same for the task named `task`: its own choice where the record has one, else the
/// suite's.
std::optional<double> AutoEnsembleDecay(const std::string& metadata, const std::string& task);

}  // namespace evolve::cli
