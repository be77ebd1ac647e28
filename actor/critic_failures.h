#pragma once
/// @file
/// Labelled rollouts for training the progress critic (issue 16 section 3): perturbed
/// scripted experts that stall, drop the carried object, or place it 12-20 cm off its
/// target, each with a per-frame progress label that says the truth, and, taking turns with
/// them, successes watched 32 steps past the finish (progress 1 throughout the hold): the
/// positive side of the phases a failure shares with a success (a release, a retreat); when
/// asked for, the wrong object carried instead (labelled no progress from that skill on). Up to the
/// perturbation a rollout is the unperturbed expert's (same init state, same expert seed),
/// so its frames carry the expert's time progress t / (T - 1), T the length of the
/// unperturbed expert's successful run; after it a stall keeps the progress where it
/// was, a drop sends it back to where the sub-goal began, and a wrong placement holds it
/// through the carry and sends it back on release. Init states come from the critic's seed
/// range at indices [500000, 900000), apart from those of `evolve critic-eval`'s
/// validation sets (below 500000); the oracle is used only here, offline, to discard a
/// perturbed rollout that succeeded anyway. Built on the calling thread (it renders).

#include <cstdint>
#include <functional>
#include <vector>

#include "actor/sim/task_spec.h"
#include "critic/labelled_rollout.h"

namespace evolve {

struct CriticFailureOptions {
  int per_task = 12;  ///< rollouts per task, the kinds taking turns (stall, drop, wrong-target, success)
  int image = 64;     ///< stored frame size (the critic's input)
  uint64_t seed = 0;  ///< selects the init states and the perturbations, in [0, 4)
  /// Also the wrong object (DecoyObject: the other black bowl of a spatial scene) moved by
  /// the expert's skill instead, labelled with the progress at that skill's start
  /// throughout, in turn with the other kinds in tasks that have a decoy. Off: the kinds
  /// and their random draws are those of every published critic.
  bool wrong_object = false;
};

/// Builds the failure rollouts of every task of `suite`. `progress(done, total)` reports
/// progress. Throws std::invalid_argument for a bad option and std::runtime_error when a
/// scene fails to build or rendering is unavailable.
std::vector<LabelledRollout> BuildCriticFailures(const SuiteSpec& suite, const CriticFailureOptions& options,
                                                 const std::function<void(int, int)>& progress);

}  // namespace evolve
