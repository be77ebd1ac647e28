#pragma once
/// @file
/// One test-time-training rollout as DESIGN.md sections 5.3 and 5.4 define it: the policy
/// samples chunks at a temperature from the env's current state; every Δ_check steps the
/// accumulative progress estimator asks the critic about frame pairs, and the rollout ends
/// when the estimate passes τ or at the horizon; the reward is the estimator's. Where the
/// critic's answers come from is the caller's: a local model (the single-process loop) or
/// the LCM critic pool (evolve-actor).
///
/// Only the reward mode "oracle" (a baseline) consults the simulator's success; for every
/// other mode no code path here reaches it (GoalOracle counts its calls; tests check).
/// One thread; env, renderer and policy belong to the caller and outlive the call.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "actor/sim/scene_renderer.h"
#include "actor/sim/sim_env.h"
#include "actor/policy_rollout.h"
#include "actor/rollout_execution.h"
#include "critic/progress_estimator.h"
#include "learner/vla_policy.h"

namespace evolve {

struct ScoredRolloutOptions {
  int horizon = 0;             ///< H_max, control steps
  float temperature = 1.6f;
  uint64_t seed = 0;           ///< sampling seed
  std::string reward = "interval";  ///< interval, interval-start-check, vanilla, uniform-K, binary, oracle
  double tau = 0.95;
  int done_checks = 1;         ///< ProgressOptions::done_checks
  bool commit_final = false;   ///< TttConfig::commit_final
  bool reward_peak = false;    ///< TttConfig::reward_peak
  bool peak_truncate = false;  ///< TttConfig::peak_truncate (with reward_peak only)
  /// Size of the frames the critic is given (TttConfig::critic_image); 0: the policy's input size.
  int critic_image = 0;
  /// Act with the argmax instead of sampling (TttConfig::greedy_members); the recorded
  /// log-probabilities are still those of the tokens at `temperature`.
  bool greedy = false;
  /// RolloutOptions::sample_window (TttConfig::sample_window): 0 samples from every bin.
  int sample_window = 0;
  /// How the policy is executed (TttConfig::execution). Whole chunks by default; otherwise
  /// one plan per 8 steps is recorded, at an offset drawn from `seed`
  /// (RolloutOptions::record_offset).
  RolloutExecution execution;
  /// When set: render, policy and physics seconds (RolloutOptions::times), "critic" (asking
  /// the critic, request to answer) and "lcm" (the service hook) are added to it.
  TimeShares* times = nullptr;
  /// RolloutOptions::limits; a rollout they end as unsafe is rewarded 0 in every mode.
  const SafetyLimits* limits = nullptr;
  /// RolloutOptions::halt (an emergency stop); a halted rollout is abandoned: its
  /// result.halted is set and its reward means nothing.
  std::function<bool()> halt;
  /// When set: called at every chunk boundary with the step count, the agentview frame just
  /// rendered (size x size x 3, RGB, upright) and the critic's latest progress estimate in
  /// [0, 1] (-1 in oracle mode); for watching a run (frame_t), never for the reward.
  std::function<void(int step, const uint8_t* agentview, int size, double progress)> on_frame;
};

/// The critic's answers c in [-100, 100] for frame pairs; each frame is agentview
/// (s x s x 3) then eye_in_hand (s x s x 3), contiguous, s = `image` (RolloutScorer::image()).
using CriticFn = std::function<std::vector<double>(const std::vector<std::pair<const uint8_t*, const uint8_t*>>& pairs,
                                                   int image)>;

struct ScoredRollout {
  RolloutResult result;  ///< with recorded chunks (cut at the peak with peak_truncate)
  double reward = 0;     ///< in [0, 1]
  int critic_calls = 0;
};

/// The reward side of one scored rollout, shared by RunScoredRollout and LockstepRollouts:
/// at every chunk boundary it keeps the frame and names the frame pairs the critic must
/// score (none in oracle mode, or when no check is due), then takes the critic's answers
/// and says whether the rollout ends there; at the end it gives the reward. One thread;
/// `options` and `env` outlive it.
class RolloutScorer {
 public:
  /// Frame pairs to score, pointers into frames this scorer keeps until it is destroyed.
  using Pairs = std::vector<std::pair<const uint8_t*, const uint8_t*>>;
  /// `image` is the policy's input size: the critic's frames' unless options.critic_image
  /// names another. Throws
  /// std::invalid_argument for an unknown reward mode, a horizon < 1, or a critic reward
  /// without a critic (`has_critic` false).
  RolloutScorer(const ScoredRolloutOptions& options, int image, const SimEnv& env, bool has_critic);
  /// At the boundary after `step` control steps, with the frames just rendered (S x S x 3
  /// each): calls on_frame, keeps the frame, and returns the pairs to score.
  const Pairs& Boundary(int step, const uint8_t* agentview, const uint8_t* eye, int S);
  /// With the critic's answers to Boundary's pairs (empty when it named none): true ends
  /// the rollout (done, or in oracle mode the task succeeded).
  bool Decide(int step, const std::vector<double>& values);
  /// The finished rollout's reward and critic calls, with its result moved in.
  ScoredRollout Finish(RolloutResult result) const;
  /// Size of the frames Boundary's pairs point to.
  int image() const { return image_; }

 private:
  const ScoredRolloutOptions& o_;
  const SimEnv& env_;
  const int image_;
  std::unique_ptr<ProgressEstimator> estimator_;  // empty in oracle mode
  std::map<int, std::vector<uint8_t>> frames_;    // step -> agentview then eye_in_hand, image^2 x 3 each
  Pairs pairs_;
  bool success_ = false;
};

/// Cuts `r` after its first `steps` control steps: steps, the chunks (rows, tokens and
/// log-probabilities) that began before that step, and recorded frames. Throws
/// std::invalid_argument when `steps` is not in [1, r->steps].
void TruncateRollout(int steps, RolloutResult* r);

/// The PolicyRollout options of a scored rollout (horizon, sampling, recorded chunks, times,
/// limits, halt); on_chunk is the caller's.
RolloutOptions RolloutOptionsFor(const ScoredRolloutOptions& options);

/// Runs one rollout from the env's current state (the caller resets it). `critic` is not
/// called in oracle mode and may be empty there. `service`, when given, is called at every
/// chunk boundary (an actor keeps its LCM traffic flowing). Throws std::invalid_argument
/// for an unknown reward mode or a horizon < 1.
ScoredRollout RunScoredRollout(const VlaPolicy& policy, const float* params, SimEnv& env, SceneRenderer& renderer,
                               const ScoredRolloutOptions& options, const CriticFn& critic,
                               const std::function<void()>& service = {});

}  // namespace evolve
