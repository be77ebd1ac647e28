#pragma once
/// @file
/// LocalTtt: test-time training in one process — the work the distributed system spreads
/// over actors, critic workers, learner and coordinator, done in a loop: for every task,
/// a group of G rollouts from one test-time init state at temperature 1.6, each scored by
/// the progress critic through accumulative progress estimation (which also ends the
/// rollout), GRPO advantages with dynamic sampling, one policy update per group, and the
/// horizon stages of section 5.5. It is the baseline `evolve bench ttt` compares the
/// distributed system against, and a reference implementation of the method.
///
/// In every reward mode but kOracle, no code path reaches the simulator's success: the
/// oracle is constructed only for kOracle. One thread (it renders).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "actor/scored_rollout.h"
#include "actor/sim/task_spec.h"
#include "coordinator/horizon_schedule.h"
#include "coordinator/ttt_config.h"
#include "critic/ensemble_scorer.h"
#include "critic/progress_critic.h"
#include "learner/demo_anchor.h"
#include "critic/progress_estimator.h"
#include "learner/grpo.h"
#include "learner/nn/adam.h"
#include "learner/vla_policy.h"

namespace evolve {

struct LocalTttOptions {
  int iterations = 12;
  int group = 8;
  float temperature = 1.0f;  ///< see TttConfig::temperature
  std::string reward = "interval";  ///< interval, interval-start-check, vanilla, uniform-K, binary, oracle
  double tau = 0.95;
  int done_checks = 1;  ///< see TttConfig::done_checks
  std::string critic_ensemble = "min";  ///< see TttConfig::critic_ensemble (several critics only)
  double critic_ensemble_k = 1.0;       ///< see TttConfig::critic_ensemble_k
  bool commit_final = false;  ///< see TttConfig::commit_final
  bool reward_peak = false;   ///< see TttConfig::reward_peak
  bool peak_truncate = false; ///< see TttConfig::peak_truncate
  int critic_image = 0;       ///< see TttConfig::critic_image
  int greedy_members = 0;  ///< see TttConfig::greedy_members
  int sample_window = 0;   ///< see TttConfig::sample_window
  std::vector<RolloutExecution> execution;  ///< TttConfig::ExecutionPerTask (empty: whole chunks)
  HorizonSchedule horizon;
  float lr = 3e-5f;  ///< 1e-4 degraded the policy in the first runs, even with the oracle reward
  int epochs = 1;        ///< Adam steps per group (PPO-style epochs, the ratio clip bounds them)
  int lr_warmup_steps = 0;  ///< TttConfig::lr_warmup_steps
  double advantage_std_floor = 0.0;  ///< see TttConfig::advantage_std_floor
  bool advantage_positive_only = false;  ///< see TttConfig::advantage_positive_only
  double kl_beta = 0.0;  ///< see TttConfig::kl_beta; the reference is *params at construction
  double trust_region_kl = 0.0;  ///< see TttConfig::trust_region_kl
  bool freeze_encoder = false;  ///< see TttConfig::freeze_encoder
  int update_threads = 1;  ///< see TttConfig::update_threads
  int refills = 2;       ///< dynamic sampling: new groups tried when all rewards are equal
  /// See TttConfig::synchronous: all of an iteration's groups sampled with the weights it
  /// started with, then applied in task order (false: each group applied before the next is
  /// sampled).
  bool synchronous = true;
  int groups_per_step = 1;  ///< see TttConfig::groups_per_step (synchronous only)
  bool gradient_surgery = false;  ///< see TttConfig::gradient_surgery
  uint64_t seed = 0;
  std::vector<int> tasks;  ///< empty: all tasks of the suite
  int max_horizon = 0;     ///< caps every task's max steps (0: the suite's own)

  /// The options a distributed run of `config` uses, for the same work in one process.
  static LocalTttOptions FromConfig(const TttConfig& config);
};

struct TttIterationMetrics {
  int iteration, stage, horizon;
  int64_t weight_version;
  double mean_reward;
  long critic_calls;
  int rollouts, groups_used, groups_dropped;
  double seconds;
};

class LocalTtt {
 public:
  LocalTtt(const SuiteSpec& suite, const VlaPolicy& policy, nn::Vec* policy_params, const ProgressCritic* critic,
           const nn::Vec* critic_params, LocalTttOptions options);
  /// A critic ensemble (EnsembleScorer, combined by options.critic_ensemble), as the critic
  /// workers of `evolve ttt --critic a,b,c` answer; empty only with the oracle reward. The
  /// critics and their parameters outlive the object.
  LocalTtt(const SuiteSpec& suite, const VlaPolicy& policy, nn::Vec* policy_params,
           std::vector<EnsembleScorer::Member> critics, LocalTttOptions options);
  /// Adds the demonstration anchor's behaviour cloning to every GRPO step (TttConfig::
  /// demo_loss); nullptr: none. Call before Run().
  void SetDemoAnchor(std::unique_ptr<DemoAnchor> anchor) { anchor_ = std::move(anchor); }
  /// Runs every iteration, calling `report` after each.
  void Run(const std::function<void(const TttIterationMetrics&)>& report);
  int64_t weight_version() const { return version_; }

 private:
  /// The GRPO options of every update: the KL penalty, the frozen encoder, the threads.
  GrpoOptions UpdateOptions() const {
    return {.kl_beta = options_.kl_beta,
            .frozen_params = options_.freeze_encoder ? policy_.encoder_params() : 0,
            .max_kl = options_.trust_region_kl,
            .threads = options_.update_threads,
            .gradient_surgery = options_.gradient_surgery};
  }
  const SuiteSpec& suite_;
  const VlaPolicy& policy_;
  nn::Vec* params_;
  nn::Vec ref_params_;  // *params_ at construction, kept when kl_beta > 0
  std::vector<EnsembleScorer::Member> critics_;
  LocalTttOptions options_;
  nn::Adam adam_;
  std::unique_ptr<DemoAnchor> anchor_;
  int64_t version_ = 0;
};

}  // namespace evolve
