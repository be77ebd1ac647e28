#pragma once
/// @file
/// The policy's own rollouts as critic training data (issue 16 section 3): the critic is
/// fooled on the long suite by what the policy does (a failed rollout of its own looks
/// finished), not by what the scripted expert does wrong, so the rollouts it learns from
/// should include the policy's. Each is sampled at the test-time temperature from an init
/// state of the critic's seed range at indices [900000, 1000000), apart from the critic's
/// validation sets (below 500000) and its perturbed-expert failures ([500000, 900000)), and
/// never from a TTT state; every `stride`-th frame is kept, labelled by
/// PredicateProgressLabels from the oracle's goal fraction, which is asked here, offline,
/// when the data is made (the only use of the oracle; the TTT run that later uses the critic
/// never calls it). Kinds: "policy-success" and "policy-failure". Built on the calling
/// thread (it renders).

#include <cstdint>
#include <functional>
#include <vector>

#include "actor/sim/task_spec.h"
#include "critic/labelled_rollout.h"
#include "learner/vla_policy.h"

namespace evolve {

struct PolicyCriticRolloutOptions {
  int per_task = 16;               ///< rollouts per task, [0, 1000]
  int image = 64;                  ///< stored frame size (the critic's input)
  uint64_t seed = 0;               ///< selects the init states and the sampling, [0, 4)
  float temperature = 1.0f;        ///< as a test-time rollout samples (TttConfig::temperature)
  int stride = 4;                  ///< every stride-th frame is kept (and the last), [1, 64]
  /// After a success: this many steps with the gripper open and still, every stride-th
  /// frame kept at full progress, [0, 64]. The experts' successes in the critic's data are
  /// held 32 steps; without a hold a policy success ends on its one finished frame, and a
  /// critic trained on it learns that the policy's own rollouts never look finished.
  int success_hold = 0;
  /// The policy and its parameters (not owned; they outlive the call).
  const VlaPolicy* policy = nullptr;
  const float* params = nullptr;
};

/// Builds `per_task` labelled rollouts of every task of `suite`. `progress(done, total)`
/// reports progress. Throws std::invalid_argument for a bad option and std::runtime_error
/// when a scene fails to build or rendering is unavailable.
std::vector<LabelledRollout> BuildPolicyCriticRollouts(const SuiteSpec& suite, const PolicyCriticRolloutOptions& options,
                                                       const std::function<void(int, int)>& progress);

}  // namespace evolve
