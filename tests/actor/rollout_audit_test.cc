// The audit's table, computed by hand on six rollouts over two iterations.
#include "actor/rollout_audit.h"

#include <gtest/gtest.h>

#include <cmath>

namespace evolve {
namespace {

TEST(RolloutAudit, HackingMissesAndCorrelationByHand) {
  // iteration 0: done+success, done+failure, low+success; iteration 1: done+failure x2, low+failure.
  const std::vector<AuditedRollout> rs = {
      {0, 0, 0.97, true, 1.0, 40},  {0, 1, 0.96, false, 0.0, 50}, {0, 1, 0.30, true, 1.0, 60},
      {1, 2, 0.99, false, 0.5, 30}, {1, 0, 0.95, false, 0.0, 30}, {1, 0, 0.10, false, 0.0, 90},
  };
  const auto rows = AuditTable(rs, 0.95);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].iteration, 0);
  EXPECT_EQ(rows[0].rollouts, 3);
  EXPECT_EQ(rows[0].critic_done, 2);
  EXPECT_DOUBLE_EQ(rows[0].hacking, 0.5);
  EXPECT_DOUBLE_EQ(rows[0].missed, 0.5);
  EXPECT_NEAR(rows[0].oracle_success, 2.0 / 3, 1e-12);
  EXPECT_NEAR(rows[0].mean_reward, (0.97 + 0.96 + 0.30) / 3, 1e-12);
  EXPECT_NEAR(rows[0].mean_staleness, 2.0 / 3, 1e-12);
  EXPECT_NEAR(rows[0].mean_steps, 50, 1e-12);
  EXPECT_EQ(rows[1].critic_done, 2);
  EXPECT_DOUBLE_EQ(rows[1].hacking, 1.0);
  EXPECT_DOUBLE_EQ(rows[1].missed, 0.0) << "no successes: nothing to miss";
  EXPECT_EQ(rows[2].iteration, -1);
  EXPECT_EQ(rows[2].rollouts, 6);
  EXPECT_DOUBLE_EQ(rows[2].hacking, 0.75);
  // Pearson of (0.99, 0.95, 0.10) with (0.5, 0, 0): by hand.
  const double ma = (0.99 + 0.95 + 0.10) / 3, mb = 0.5 / 3;
  const double cov = (0.99 - ma) * (0.5 - mb) + (0.95 - ma) * (-mb) + (0.10 - ma) * (-mb);
  const double va = (0.99 - ma) * (0.99 - ma) + (0.95 - ma) * (0.95 - ma) + (0.10 - ma) * (0.10 - ma);
  const double vb = (0.5 - mb) * (0.5 - mb) + 2 * mb * mb;
  EXPECT_NEAR(rows[1].correlation, cov / std::sqrt(va * vb), 1e-12);
}

// A success the rollout went on to undo (the goal held at some step, not at the end) counts
// in `undone`, and among the missed in `missed_undone`.
TEST(RolloutAudit, SuccessesUndoneByTheEnd) {
  auto r = [](double reward, bool success, bool at_end) {
    AuditedRollout a;
    a.reward = reward;
    a.oracle_success = success;
    a.oracle_success_end = at_end;
    a.oracle_progress = success ? 1.0 : 0.0;
    return a;
  };
  // Successes: held (0.97), undone and missed (0.2), undone and not missed (0.7), held and
  // missed (0.1); one failure.
  const std::vector<AuditedRollout> rs = {r(0.97, true, true), r(0.2, true, false), r(0.7, true, false),
                                          r(0.1, true, true), r(0.3, false, false)};
  const auto rows = AuditTable(rs, 0.95);
  EXPECT_DOUBLE_EQ(rows[0].missed, 0.5);
  EXPECT_DOUBLE_EQ(rows[0].undone, 0.5);
  EXPECT_DOUBLE_EQ(rows[0].missed_undone, 0.5);
  const auto none = AuditTable({r(0.3, false, false)}, 0.95);
  EXPECT_DOUBLE_EQ(none[0].undone, 0.0) << "no successes: nothing undone";
  EXPECT_DOUBLE_EQ(none[0].missed_undone, 0.0);
}

TEST(RolloutAudit, WithinGroupPairsAndHowFarTheHackedGot) {
  // Group 7: success 0.9, success 0.6, failure 0.7 (progress 0.5), failure 0.96 (progress
  // 0.75, done: hacked). Pairs (success, failure): (0.9, 0.7) right, (0.9, 0.96) wrong,
  // (0.6, 0.7) wrong, (0.6, 0.96) wrong: 1 of 4. Group 8: success 0.5 against failure 0.5:
  // a tie, one half. Group 9: two failures, no pair. Ungrouped rollouts are never paired.
  auto r = [](double reward, bool success, double progress, int64_t group) {
    AuditedRollout a;
    a.reward = reward;
    a.oracle_success = success;
    a.oracle_progress = progress;
    a.group_id = group;
    return a;
  };
  const std::vector<AuditedRollout> rs = {r(0.9, true, 1, 7),   r(0.6, true, 1, 7),  r(0.7, false, 0.5, 7),
                                          r(0.96, false, 0.75, 7), r(0.5, true, 1, 8), r(0.5, false, 0, 8),
                                          r(0.2, false, 0, 9),  r(0.99, false, 0.25, 9), r(0.1, true, 1, -1)};
  const auto rows = AuditTable(rs, 0.95);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].ranked_pairs, 5);
  EXPECT_DOUBLE_EQ(rows[0].pair_accuracy, (1 + 0.5) / 5);
  EXPECT_DOUBLE_EQ(rows[0].hacked_progress, (0.75 + 0.25) / 2);
  // No group with both outcomes: no pairs, and the accuracy says it is undefined.
  const auto none = AuditTable({r(0.9, true, 1, 1), r(0.2, false, 0, 2)}, 0.95);
  EXPECT_EQ(none[0].ranked_pairs, 0);
  EXPECT_TRUE(std::isnan(none[0].pair_accuracy));
  EXPECT_DOUBLE_EQ(none[0].hacked_progress, 0);
}

// The mean reward of the oracle's successes and of its failures, by hand; NaN for an outcome
// no rollout had.
TEST(RolloutAudit, MeanRewardOfSuccessesAndOfFailuresByHand) {
  auto r = [](int64_t iteration, double reward, bool success) {
    AuditedRollout a;
    a.iteration = iteration;
    a.reward = reward;
    a.oracle_success = success;
    a.oracle_progress = success ? 1 : 0;
    return a;
  };
  // Iteration 0: successes 0.9, 0.6; failures 0.7, 0.2, 0.3. Iteration 1: successes only.
  const std::vector<AuditedRollout> rs = {r(0, 0.9, true),  r(0, 0.7, false), r(0, 0.6, true), r(0, 0.2, false),
                                          r(0, 0.3, false), r(1, 0.8, true),  r(1, 1.0, true)};
  const auto rows = AuditTable(rs, 0.95);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_NEAR(rows[0].reward_of_successes, (0.9 + 0.6) / 2, 1e-12);
  EXPECT_NEAR(rows[0].reward_of_failures, (0.7 + 0.2 + 0.3) / 3, 1e-12);
  EXPECT_NEAR(rows[1].reward_of_successes, 0.9, 1e-12);
  EXPECT_TRUE(std::isnan(rows[1].reward_of_failures)) << rows[1].reward_of_failures;
  EXPECT_NEAR(rows[2].reward_of_successes, (0.9 + 0.6 + 0.8 + 1.0) / 4, 1e-12);
  EXPECT_NEAR(rows[2].reward_of_failures, 0.4, 1e-12);
}

}  // namespace
}  // namespace evolve

namespace evolve {
namespace {

// A rollout of `task` sampled in `iteration`, as the per-task tables see it.
AuditedRollout TaskRollout(int task, int64_t iteration, double reward, bool success, int steps = 0) {
  AuditedRollout a;
  a.task = task;
  a.iteration = iteration;
  a.reward = reward;
  a.oracle_success = success;
  a.steps = steps;
  return a;
}

// Per task and iteration, by hand: task 3 in iterations 0 and 1, task 1 in iteration 1 only;
// each task's rows end with its whole run.
TEST(RolloutAudit, ByTaskSharesAndMeansByHand) {
  const auto r = TaskRollout;
  const std::vector<AuditedRollout> rs = {r(3, 0, 0.9, true, 100), r(3, 0, 0.2, false, 200), r(3, 1, 0.4, false, 300),
                                          r(1, 1, 0.8, true, 50),  r(1, 1, 0.6, true, 70)};
  const auto rows = AuditByTask(rs);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].task, 1);
  EXPECT_EQ(rows[0].iteration, 1);
  EXPECT_EQ(rows[0].rollouts, 2);
  EXPECT_DOUBLE_EQ(rows[0].oracle_success, 1.0);
  EXPECT_NEAR(rows[0].mean_reward, 0.7, 1e-12);
  EXPECT_DOUBLE_EQ(rows[0].mean_steps, 60);
  EXPECT_EQ(rows[1].task, 1);
  EXPECT_EQ(rows[1].iteration, -1);
  EXPECT_EQ(rows[2].task, 3);
  EXPECT_EQ(rows[2].iteration, 0);
  EXPECT_DOUBLE_EQ(rows[2].oracle_success, 0.5);
  EXPECT_NEAR(rows[2].mean_reward, 0.55, 1e-12);
  EXPECT_EQ(rows[3].iteration, 1);
  EXPECT_DOUBLE_EQ(rows[3].oracle_success, 0.0);
  EXPECT_EQ(rows[4].task, 3);
  EXPECT_EQ(rows[4].iteration, -1);
  EXPECT_EQ(rows[4].rollouts, 3);
  EXPECT_NEAR(rows[4].oracle_success, 1.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(rows[4].mean_steps, 200);
  EXPECT_TRUE(AuditByTask({}).empty());
}

// Trends by hand: iterations 0-7 present, so a quarter is two: 0-1 against 6-7. Task 0's
// failures' reward rises 0.3 -> 0.6 while its success falls 1/2 -> 0 over 8 rollouts each
// (the standard error of the fall sqrt(0.25 / 8) = 0.177: fooled); task 3 is the same over 2
// rollouts each (0.354: within chance, not fooled); task 1's failures' reward rises but so does
// its success; task 2 has no failure in the last quarter (no verdict); task 4 is only in the
// middle iterations (no rollouts in either quarter).
TEST(RolloutAudit, TaskTrendsFirstQuarterAgainstLastByHand) {
  auto r = [](int task, int64_t it, double reward, bool success) { return TaskRollout(task, it, reward, success); };
  std::vector<AuditedRollout> rs = {r(0, 3, 0.99, false), r(1, 0, 0.2, false), r(1, 7, 0.4, false), r(1, 7, 0.9, true),
                                    r(2, 1, 0.5, false),  r(2, 6, 0.9, true),  r(3, 0, 0.9, true),  r(3, 1, 0.3, false),
                                    r(3, 6, 0.6, false),  r(3, 7, 0.6, false), r(4, 3, 0.5, false), r(4, 2, 0.5, true),
                                    r(4, 4, 0.1, false),  r(4, 5, 0.1, false)};
  for (int k = 0; k < 4; ++k) {
    rs.push_back(r(0, k % 2, 0.9, true));
    rs.push_back(r(0, k % 2, 0.3, false));
    rs.push_back(r(0, 6 + k % 2, 0.6, false));
    rs.push_back(r(0, 6 + k % 2, 0.6, false));
  }
  const auto t = AuditTaskTrends(rs);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t[0].task, 0);
  EXPECT_EQ(t[0].first_from, 0);
  EXPECT_EQ(t[0].first_to, 1);
  EXPECT_EQ(t[0].last_from, 6);
  EXPECT_EQ(t[0].last_to, 7);
  EXPECT_EQ(t[0].rollouts_first, 8);
  EXPECT_EQ(t[0].rollouts_last, 8);
  EXPECT_DOUBLE_EQ(t[0].success_first, 0.5);
  EXPECT_DOUBLE_EQ(t[0].success_last, 0.0);
  EXPECT_NEAR(t[0].reward_first, 0.6, 1e-12);
  EXPECT_NEAR(t[0].reward_last, 0.6, 1e-12);
  EXPECT_NEAR(t[0].success_reward_first, 0.9, 1e-12);
  EXPECT_TRUE(std::isnan(t[0].success_reward_last)) << "no success in the last quarter";
  EXPECT_NEAR(t[0].failure_reward_first, 0.3, 1e-12);
  EXPECT_NEAR(t[0].failure_reward_last, 0.6, 1e-12);
  EXPECT_NEAR(t[0].success_change_se, std::sqrt(0.25 / 8), 1e-12);
  EXPECT_TRUE(t[0].fooled);
  EXPECT_EQ(t[3].task, 3);
  EXPECT_NEAR(t[3].failure_reward_last - t[3].failure_reward_first, 0.3, 1e-12);
  EXPECT_NEAR(t[3].success_change_se, std::sqrt(0.25 / 2), 1e-12);
  EXPECT_FALSE(t[3].fooled);
  EXPECT_EQ(t[1].task, 1);
  EXPECT_DOUBLE_EQ(t[1].success_first, 0.0);
  EXPECT_DOUBLE_EQ(t[1].success_last, 0.5);
  EXPECT_NEAR(t[1].failure_reward_last, 0.4, 1e-12);
  EXPECT_NEAR(t[1].success_reward_last, 0.9, 1e-12);
  EXPECT_TRUE(std::isnan(t[1].success_reward_first));
  EXPECT_FALSE(t[1].fooled);
  EXPECT_EQ(t[2].task, 2);
  EXPECT_TRUE(std::isnan(t[2].failure_reward_last));
  EXPECT_FALSE(t[2].fooled);
  EXPECT_EQ(t[4].task, 4);
  EXPECT_EQ(t[4].rollouts_first, 0);
  EXPECT_EQ(t[4].rollouts_last, 0);
  EXPECT_TRUE(std::isnan(t[4].success_first) && std::isnan(t[4].reward_last) && std::isnan(t[4].success_change_se));
  EXPECT_FALSE(t[4].fooled);
  // One iteration: both quarters are it, and nothing can be fooled.
  const auto one = AuditTaskTrends({r(0, 5, 0.4, false), r(0, 5, 0.8, true)});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].first_to, 5);
  EXPECT_EQ(one[0].last_from, 5);
  EXPECT_DOUBLE_EQ(one[0].success_first, one[0].success_last);
  EXPECT_FALSE(one[0].fooled);
  EXPECT_TRUE(AuditTaskTrends({}).empty());
}

}  // namespace
}  // namespace evolve
