#pragma once
/// @file
/// How `evolve eval` executes a policy when its --ensemble flag is 'auto' (the default): as
/// the checkpoint says. `evolve sft` ends by running its policy on the validation init states
/// (never the evaluation states) in whole chunks and with temporal ensembling at a few
/// decays, and records the best in the checkpoint's metadata:
///   "execution": {"ensemble_decay": D or null, "states": "validation", "trials_per_task": N,
///                 "success": {"off": r, "0": r, "0.5": r, "1": r}}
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

/// --ensemble auto for a checkpoint with `metadata` (JSON text): the decay its "execution"
/// record names, nullopt (whole chunks) where it names none or there is no record.
std::optional<double> AutoEnsembleDecay(const std::string& metadata);

}  // namespace evolve::cli
