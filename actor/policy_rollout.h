#pragma once
/// @file
/// Runs the VLA policy in a SimEnv for one episode: at every chunk boundary it renders both
/// cameras, runs one forward pass and executes the 8-step action chunk (argmax for
/// evaluation, sampling with a temperature for test-time training). The episode ends at
/// `max_steps`, on unstable physics, or when `stop` says so (evaluation passes the oracle;
/// test-time training passes its progress estimate, never the oracle). One thread; the
/// env, renderer and policy workspace belong to it.

#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "actor/sim/safety_limits.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/sim_env.h"
#include "lcmtypes/time_shares.h"
#include "learner/observation.h"
#include "learner/rollout_record.h"
#include "learner/vla_policy.h"

namespace evolve {

struct RolloutOptions {
  int max_steps = 0;
  bool greedy = true;
  float temperature = 1.6f;
  /// When sampling: 0 samples each token from its whole distribution at `temperature`;
  /// W >= 1 only from the bins within W of its argmax (nn::Categorical::SampleWindow), so
  /// the rollout stays in the argmax's modes. Recorded log-probabilities are still the
  /// whole distribution's at `temperature`.
  int sample_window = 0;
  uint64_t seed = 0;
  bool record_frames = false;  ///< keep every agentview frame (for videos)
  bool record_chunks = false;  ///< keep each chunk's network input, tokens and log-probabilities
  /// Steps of each chunk executed before the policy plans again, [1, 8] (receding horizon;
  /// 8 executes whole chunks). Recording chunks needs one that divides 8 (1, 2, 4 or 8).
  int execute_steps = kChunk;
  /// With recorded chunks: only the plans made at steps t with t % 8 == record_offset are
  /// recorded (network input, 56 tokens, log-probabilities; chunk_tokens holds those plans'
  /// tokens alone), so GRPO scores one plan per 8 steps whatever execute_steps is: a plan's
  /// tokens are its own sample whether or not they were all executed, and a random offset
  /// per rollout makes the sum over recorded plans an unbiased (scaled) estimate of the sum
  /// over all. A multiple of execute_steps in [0, 8); 0 with whole chunks (every plan). With
  /// an offset the step-0 plan is kept until the offset's plan is recorded (a rollout that
  /// ends before it still has one).
  /// Recording also asks on_chunk only every 8 steps and at the horizon, the critic's
  /// cadence with whole chunks.
  int record_offset = 0;
  /// Temporal ensembling (as ACT's): when set, each step's action is the weighted mean of
  /// the actions that every chunk planned in the last 8 steps gives that step, the chunk
  /// planned `a` steps before it weighted exp(-decay * a) (0: the plain mean; > 0 favours the
  /// newest plan, < 0 the oldest), in [-2, 2]. Unset: each chunk's own actions. With
  /// execute_steps 1 the policy plans at every step and 8 plans overlap. Recording
  /// chunks records the plans record_offset names, each of whose sampled tokens reach the
  /// executed actions through the blend.
  std::optional<double> ensemble_decay;
  /// With ensembling: false takes the gripper command from the newest plan alone (the arm's
  /// six are still blended), so a close the policy has just decided on is not diluted by
  /// older plans that still said open.
  bool ensemble_gripper = true;
  /// Called at every chunk boundary, before the policy acts, with the step count so far and
  /// the frames just rendered (S x S x 3 each); returning true ends the rollout there.
  std::function<bool(int, const uint8_t*, const uint8_t*, int)> on_chunk;
  /// When set: seconds spent rendering ("render"), in the policy ("policy") and stepping
  /// the simulator ("physics") are added to it (on_chunk's own time is its caller's).
  TimeShares* times = nullptr;
  /// When set: every action is clamped to them before it is stepped (counted in
  /// clamped_actions), and a state that breaks them ends the rollout as unsafe.
  const SafetyLimits* limits = nullptr;
  /// When set: asked before every simulator step; true abandons the rollout there, before
  /// the step is taken (`halted`; an emergency stop: nothing more is commanded).
  std::function<bool()> halt;
};

class PolicyRollout {
 public:
  /// `render_size` must be a multiple of the policy's input size.
  PolicyRollout(const VlaPolicy& policy, SimEnv& env, SceneRenderer& renderer);

  /// Adds a member to a policy ensemble (a product of experts): at every boundary Run
  /// forwards the main policy and each member on the same observation (each member reads it
  /// as its own config says) and acts on nn::Categorical::MeanLogSoftmax of their logits.
  /// `policy` and `params` must outlive this. Run only: Begin refuses recorded chunks with
  /// members (GRPO scores one policy's tokens), and the stepwise calls below use the main
  /// policy alone.
  void AddMember(const VlaPolicy& policy, const float* params);
  int members() const { return static_cast<int>(members_.size()); }

  /// Runs from the current state of the env (the caller resets it). `stop(env)` is asked
  /// after every step.
  RolloutResult Run(const float* params, const RolloutOptions& options,
                    const std::function<bool(const SimEnv&)>& stop);

  // Stepwise, for LockstepRollouts (several rollouts, one batched forward per chunk): Run is
  // Begin, then at every chunk boundary Render, the caller's decision to end (Finish) or
  // go on (AddTo a batch row, the batch's forward, Act with that row's logits), until over().

  /// Starts a rollout from the env's current state; throws std::invalid_argument for bad
  /// options (as Run). `options` and `stop` must outlive the rollout.
  void Begin(const RolloutOptions& options, const std::function<bool(const SimEnv&)>* stop);
  /// True once the rollout has ended (finished, unstable, unsafe, halted or stopped).
  bool over() const { return over_; }
  /// True at a boundary where the horizon is reached: the caller ends it (Finish).
  bool at_horizon() const { return result_.steps >= options_->max_steps; }
  /// True at a boundary where the chunk hook (the critic's check) is due: every boundary,
  /// or with recorded chunks every 8 steps and at the horizon (RolloutOptions::record_offset).
  bool AsksChunkHook() const;
  /// Renders both cameras of the current state (the frames agentview() and eye() return).
  void Render();
  const uint8_t* agentview() const { return agentview_.data(); }
  const uint8_t* eye() const { return eye_.data(); }
  /// Ends the rollout here; `stopped` is recorded in the result.
  void Finish(bool stopped);
  /// Writes this boundary's observation into row `row` of `batch` (sized by the caller).
  void AddTo(VlaPolicy::Batch* batch, int row) const;
  /// Takes this rollout's logits (`logits` row `row`, from the forward of `batch`, whose row
  /// `row` AddTo wrote), samples (or takes the argmax of) the chunk and executes it.
  void Act(const VlaPolicy::Batch& batch, const nn::Mat& logits, int row);
  /// The result so far; whole once over().
  RolloutResult& result() { return result_; }

 private:
  const VlaPolicy& policy_;
  SimEnv& env_;
  SceneRenderer& renderer_;
  VlaPolicy::Workspace ws_;
  VlaPolicy::Batch batch_;
  std::vector<uint8_t> agentview_, eye_;
  std::vector<int> tokens_;
  // The ensemble's other members (AddMember), each with its own input batch and activations.
  struct Member {
    const VlaPolicy* policy;
    const float* params;
    VlaPolicy::Batch batch;
    VlaPolicy::Workspace ws;
  };
  std::vector<Member> members_;
  PolicyObservation Observation() const;
  // Temporal ensembling (RolloutOptions::ensemble_decay): the plans that still cover a step.
  struct Plan {
    int start;                    // the step the chunk's first action is for
    std::vector<double> actions;  // kChunk x kActionDims
  };
  std::vector<Plan> plans_;
  Action Blend(int step) const;
  // The rollout in progress (Begin).
  const RolloutOptions* options_ = nullptr;
  const std::function<bool(const SimEnv&)>* stop_ = nullptr;
  RolloutResult result_;
  std::mt19937_64 rng_;
  GraspCycleCounter cycles_;  // the policy's phase input (VlaPolicyConfig::phase)
  bool over_ = true;
};

}  // namespace evolve
