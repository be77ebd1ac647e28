#pragma once
/// @file
/// The critic's validation set (issue: "how good is the estimate"): for one suite, a
/// balanced set of successful rollouts (the scripted expert) and failed rollouts (perturbed
/// experts that drop the object, aim at a wrong target, or stall), labelled by the oracle —
/// the only place the oracle is used in critic validation. Every frame of every rollout is
/// kept (both cameras, downsampled to the critic's input), so any strategy can be scored
/// offline. Built on the calling thread (it renders).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "actor/task_spec.h"

namespace evolve {

struct ValidationRollout {
  int task = 0;
  std::string instruction;
  bool success = false;        ///< oracle label at the end
  double final_progress = 0;   ///< 1 for success, else the fraction of goal predicates holding
  std::string kind;            ///< "expert", "drop", "wrong-target", "stall"
  int image = 0;               ///< frame size (square)
  std::vector<std::vector<uint8_t>> agentview, eye_in_hand;  ///< one per step, step 0 first
  int steps() const { return static_cast<int>(agentview.size()) - 1; }
};

struct ValidationOptions {
  int successes = 100, failures = 100;  ///< spread evenly over the suite's tasks
  int image = 64;                       ///< stored frame size
  uint64_t seed = 0;                    ///< selects critic-range init states
};

/// Builds the set for `suite`. `progress(done, total)` reports progress. Throws
/// std::runtime_error when a scene fails to build or rendering is unavailable.
std::vector<ValidationRollout> BuildValidationSet(const SuiteSpec& suite, const ValidationOptions& options,
                                                  const std::function<void(int, int)>& progress);

}  // namespace evolve
