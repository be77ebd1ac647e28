#pragma once
/// @file
/// The critic's validation set (issue: "how good is the estimate"): for one suite, a
/// balanced set of successful rollouts (the scripted expert's, and optionally a weak
/// policy's own) and failed rollouts (perturbed experts that drop the object, aim at a
/// wrong target, or stall, and, when a weak policy is given, that policy's own failed
/// rollouts), labelled by the oracle —
/// the only place the oracle is used in critic validation. Every frame of every rollout is
/// kept (both cameras, downsampled to the critic's input), so any strategy can be scored
/// offline. Built on the calling thread (it renders).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "actor/sim/task_spec.h"
#include "learner/vla_policy.h"

namespace evolve {

struct ValidationRollout {
  int task = 0;
  std::string instruction;
  bool success = false;        ///< oracle label at the end
  double final_progress = 0;   ///< 1 for success, else the fraction of goal predicates holding
  std::string kind;            ///< "expert", "drop", "wrong-target", "stall", "policy", "wrong-object"
  int image = 0;               ///< frame size (square)
  std::vector<std::vector<uint8_t>> agentview, eye_in_hand;  ///< one per step, step 0 first
  int steps() const { return static_cast<int>(agentview.size()) - 1; }
};

struct ValidationOptions {
  int successes = 100, failures = 100;  ///< spread evenly over the suite's tasks
  int image = 64;                       ///< stored frame size
  uint64_t seed = 0;                    ///< selects critic-range init states
  /// Optional weak policy (not owned; it and its parameters outlive the call). When set,
  /// its failed rollouts, sampled at `policy_temperature` as test-time training samples,
  /// are a fourth kind of failure, in turn with the three perturbed experts.
  const VlaPolicy* policy = nullptr;
  const float* policy_params = nullptr;
  float policy_temperature = 1.0f;
  /// With a policy: up to this many of the `successes` are the policy's own sampled
  /// successes (kind "policy", spread over the tasks like the rest, each held still for
  /// the same 32 steps as an expert's), the successes test-time training must recognise.
  /// A task whose policy has not succeeded after `policy_success_tries` tries per wanted
  /// success has the rest of its share filled by the expert. 0: every success is the expert's.
  int policy_successes = 0;
  int policy_success_tries = 30;
  /// Also the wrong object (DecoyObject: the expert moves the other black bowl of a spatial
  /// scene instead) as a kind of failure, in turn with the others, in tasks whose scene has
  /// a decoy. Off: the published sets, unchanged.
  bool wrong_object = false;
};

/// Builds the set for `suite`. `progress(done, total)` reports progress. Throws
/// std::invalid_argument for a policy without parameters, or policy successes without a
/// policy or more of them than `successes`; std::runtime_error when a scene fails to build
/// or rendering is unavailable.
std::vector<ValidationRollout> BuildValidationSet(const SuiteSpec& suite, const ValidationOptions& options,
                                                  const std::function<void(int, int)>& progress);

}  // namespace evolve
