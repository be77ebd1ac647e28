#pragma once
/// @file
/// RolloutExecution: how a TTT rollout executes the policy's plans (TttConfig::execution, per
/// task): steps of each plan executed before the next (RolloutOptions::execute_steps) and,
/// when set, the decay of temporal ensembling (RolloutOptions::ensemble_decay). Plain data,
/// shared by the run configuration and the actors.

#include <optional>

namespace evolve {

struct RolloutExecution {
  int execute_steps = 8;
  std::optional<double> ensemble_decay;
  /// Whole chunks, as every published figure.
  bool whole() const { return execute_steps == 8 && !ensemble_decay; }
};

}  // namespace evolve
