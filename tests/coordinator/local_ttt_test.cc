// The single-process TTT loop: horizon stages, updates and metrics, and the proof that no
// reward mode but oracle reads the simulator's success.
#include "coordinator/local_ttt.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "actor/sim/goal_oracle.h"
#include "actor/sim/suites.h"

namespace evolve {
namespace {

TEST(HorizonSchedule, StagesGrowToTheSuiteMaximum) {
  HorizonSchedule h;
  h.iterations_per_stage = 2;
  EXPECT_EQ(h.Stage(0), 0);
  EXPECT_EQ(h.Stage(3), 1);
  EXPECT_EQ(h.Stage(100), 2);
  EXPECT_EQ(h.Horizon(0, 520), 208);
  EXPECT_EQ(h.Horizon(2, 520), 368);
  EXPECT_EQ(h.Horizon(5, 520), 520);
  h.enabled = false;
  EXPECT_EQ(h.Horizon(0, 220), 220) << "never past the suite maximum";
  h.fractions = {0.5, 0.4, 1.0};
  EXPECT_THROW(h.Validate(), std::invalid_argument);
  h.fractions = {0.5, 0.9};
  EXPECT_THROW(h.Validate(), std::invalid_argument);
}

struct TttRun {
  std::vector<TttIterationMetrics> metrics;
  long oracle_calls;
  int64_t version;
  nn::Vec before, after;
};

TttRun RunTtt(const std::string& reward, std::vector<int> tasks = {7}, int groups_per_step = 1) {
  const SuiteSpec& suite = FindSuite("goal");
  VlaPolicy policy(VlaPolicy::Config{64, 32});
  ProgressCritic critic(ProgressCritic::Config{64, 16});
  TttRun run;
  nn::Vec params, cparams;
  policy.Init(&params, 1);
  critic.Init(&cparams, 2);
  std::srand(7);  // Eigen's Random draws from std::rand: the same critic in every call
  cparams += nn::Vec::Random(cparams.size()) * 0.5f;  // an untrained but opinionated critic
  run.before = params;
  LocalTttOptions o;
  o.iterations = 2;
  o.group = 3;
  o.reward = reward;
  o.tasks = tasks;
  o.groups_per_step = groups_per_step;
  o.tau = 0.5;
  o.horizon.iterations_per_stage = 1;
  o.horizon.fractions = {0.1, 1.0};
  const long oracle_before = OracleCalls();
  LocalTtt ttt(suite, policy, &params, &critic, &cparams, o);
  ttt.Run([&](const TttIterationMetrics& m) { run.metrics.push_back(m); });
  run.oracle_calls = OracleCalls() - oracle_before;
  run.version = ttt.weight_version();
  run.after = params;
  return run;
}

TEST(LocalTtt, CriticRewardsNeverReadTheSimulatorsSuccess) {
  for (const char* reward : {"interval", "vanilla", "uniform-4", "binary"}) {
    const TttRun run = RunTtt(reward);
    EXPECT_EQ(run.oracle_calls, 0) << reward << " consulted the oracle";
    ASSERT_EQ(run.metrics.size(), 2u) << reward;
    EXPECT_EQ(run.metrics[0].horizon, 32) << "stage 0 caps at 0.1 of 300 steps, whole chunks";
    EXPECT_EQ(run.metrics[1].horizon, 300);
    EXPECT_GT(run.metrics[0].critic_calls, 0) << reward;
    EXPECT_GE(run.metrics[0].rollouts, 3);
  }
}

TEST(LocalTtt, OracleBaselineDoesReadIt) {
  const TttRun run = RunTtt("oracle");
  EXPECT_GT(run.oracle_calls, 0);
  EXPECT_EQ(run.metrics[0].critic_calls, 0);
}

TEST(LocalTtt, GroupsWithDifferentRewardsUpdateTheWeights) {
  const TttRun run = RunTtt("interval");
  int used = 0;
  for (const auto& m : run.metrics) used += m.groups_used;
  ASSERT_GT(used, 0) << "no group had unequal rewards: the test would show nothing";
  EXPECT_EQ(run.version, used);
  EXPECT_NE(run.before, run.after);
}

TEST(LocalTtt, OneAdamStepPerIterationWithGroupsPerStepZero) {
  const TttRun per_group = RunTtt("interval", {3, 7}, 1), per_iteration = RunTtt("interval", {3, 7}, 0);
  int used = 0, iterations_used = 0, used_per_group = 0;
  for (const auto& m : per_iteration.metrics) {
    used += m.groups_used;
    iterations_used += m.groups_used > 0;
  }
  for (const auto& m : per_group.metrics) used_per_group += m.groups_used;
  ASSERT_GT(used, iterations_used) << "no iteration used two groups: the test would show nothing";
  EXPECT_EQ(per_iteration.version, iterations_used) << "one step per iteration";
  EXPECT_EQ(per_group.version, used_per_group) << "one step per group";
  // Synchronous: the first iteration samples with the starting weights either way.
  EXPECT_EQ(per_group.metrics[0].mean_reward, per_iteration.metrics[0].mean_reward);
  EXPECT_NE(per_group.after, per_iteration.after);
}

TEST(LocalTtt, BadOptionsAreRejected) {
  const SuiteSpec& suite = FindSuite("goal");
  VlaPolicy policy;
  nn::Vec params;
  policy.Init(&params, 1);
  LocalTttOptions o;
  EXPECT_THROW(LocalTtt(suite, policy, &params, nullptr, nullptr, o), std::invalid_argument) << "interval needs a critic";
  o.reward = "magic";
  EXPECT_THROW(LocalTtt(suite, policy, &params, nullptr, nullptr, o), std::invalid_argument);
  o.reward = "oracle";
  o.group = 1;
  EXPECT_THROW(LocalTtt(suite, policy, &params, nullptr, nullptr, o), std::invalid_argument);
}

}  // namespace
}  // namespace evolve
