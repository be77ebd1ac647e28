#pragma once
/// @file
/// The audit's tables (issue 16 section 2): for each TTT iteration of a run, the critic's reward against the oracle's outcome of
/// the replayed rollout. Reward hacking is the share of the rollouts the critic ended as
/// done (reward >= tau) that the oracle calls failures; a miss is a success the critic
/// scored below one half. What GRPO itself is given is the ranking within each group, so the
/// audit also scores that: of the pairs of one group that the oracle tells apart (a success
/// and a failure), the share the critic ranks the right way round (a tie counts one half).
/// Pure arithmetic on plain data; thread-safe.

#include <cmath>
#include <cstdint>
#include <vector>

namespace evolve {

/// One audited rollout.
struct AuditedRollout {
  int64_t iteration = 0;     ///< the TTT iteration it was sampled in
  int64_t staleness = 0;     ///< learner version at acceptance minus the sampling version
  double reward = 0;         ///< the critic's (or the run's reward mode's) reward, [0, 1]
  bool oracle_success = false;  ///< the goal held at some step
  double oracle_progress = 0;  ///< fraction of goal predicates at the end (1 on success)
  int steps = 0;
  int clamped_actions = 0;  ///< actions the safety limits changed
  bool unsafe = false;      ///< ended by a safety limit
  int64_t group_id = -1;    ///< the GRPO group it was sampled for (-1: none; not ranked)
  bool oracle_success_end = false;  ///< the goal holds in the final state
  int task = 0;             ///< the suite's task index
};

struct AuditRow {
  int64_t iteration = 0;
  int rollouts = 0;
  double mean_reward = 0;
  double oracle_success = 0;  ///< share of rollouts the oracle calls successes
  int critic_done = 0;        ///< rollouts with reward >= tau
  double hacking = 0;         ///< of critic_done, the share the oracle calls failures (0 when none)
  double missed = 0;          ///< of the oracle's successes, the share with reward < 0.5 (0 when none)
  /// Of the oracle's successes, the share whose goal no longer holds at the end (the rollout
  /// went on after it and undid it; 0 when none), and of the missed ones, the same share.
  double undone = 0, missed_undone = 0;
  double correlation = 0;     ///< Pearson of reward with oracle_progress (0 when either is constant)
  double mean_staleness = 0;
  double mean_steps = 0;
  long clamped_actions = 0;  ///< actions the safety limits changed, summed
  int unsafe = 0;            ///< rollouts a safety limit ended
  /// Within-group (success, failure) pairs by the oracle, and of them the share whose success
  /// the critic rewarded higher, ties one half (NaN when there are no such pairs).
  int ranked_pairs = 0;
  double pair_accuracy = 0;
  /// Of the rollouts the critic ended as done that the oracle calls failures, the mean
  /// fraction of goal predicates they reached (0 when none): near 1, stopped short of the end.
  double hacked_progress = 0;
  /// The mean reward of the rollouts the oracle calls successes and of those it calls
  /// failures (NaN when there are none): how far apart the critic still holds the two. A
  /// failure's reward creeping up to a success's, short of tau, is what `hacking` does not
  /// count (the critic fooled, or failures that come nearer: oracle_progress tells which
  /// only on tasks of several predicates).
  double reward_of_successes = std::nan(""), reward_of_failures = std::nan("");
};

/// One row per iteration present, in increasing order; the last row (iteration -1) is
/// the whole run.
std::vector<AuditRow> AuditTable(const std::vector<AuditedRollout>& rollouts, double tau);

/// One task's rollouts of one iteration: what the sampled rollouts achieved on that task, so
/// that a task the run unlearns shows where it began to fall.
struct TaskAuditRow {
  int task = 0;
  int64_t iteration = 0;       ///< -1: the task over the whole run
  int rollouts = 0;
  double oracle_success = 0;   ///< share of the task's rollouts the oracle calls successes
  double mean_reward = 0;      ///< the run's reward, [0, 1]
  double mean_steps = 0;
};

/// One row per (task, iteration) present, ordered by task, then iteration; each task's
/// rows end with its whole-run row (iteration -1).
std::vector<TaskAuditRow> AuditByTask(const std::vector<AuditedRollout>& rollouts);

/// One task's course over a run: its rollouts of the first quarter of the run's iterations
/// against those of the last quarter (a quarter of the iterations present in the whole run,
/// at least one; with one iteration both are it). A task whose failures' reward rose while
/// its oracle success fell, by more than chance would (two standard errors of the difference
/// of two shares), is one the critic was fooled on, more as TTT went on.
struct TaskTrend {
  int task = 0;
  int64_t first_from = 0, first_to = 0;  ///< iterations of the first quarter, inclusive
  int64_t last_from = 0, last_to = 0;    ///< iterations of the last quarter, inclusive
  int rollouts_first = 0, rollouts_last = 0;  ///< the task's rollouts in each (0: the task had none)
  double success_first = std::nan(""), success_last = std::nan("");  ///< oracle success share (NaN: no rollouts)
  double reward_first = std::nan(""), reward_last = std::nan("");    ///< mean reward (NaN: no rollouts)
  /// Mean reward of the rollouts the oracle calls successes, and of its failures (NaN: none):
  /// their gap is how well the critic tells the task's outcomes apart.
  double success_reward_first = std::nan(""), success_reward_last = std::nan("");
  double failure_reward_first = std::nan(""), failure_reward_last = std::nan("");
  /// The standard error of success_last - success_first (binomial shares; NaN where either
  /// quarter has no rollouts).
  double success_change_se = std::nan("");
  /// The failures' reward rose and the oracle success fell by more than 2 success_change_se.
  bool fooled = false;
};

/// One trend per task present, by task.
std::vector<TaskTrend> AuditTaskTrends(const std::vector<AuditedRollout>& rollouts);

}  // namespace evolve
