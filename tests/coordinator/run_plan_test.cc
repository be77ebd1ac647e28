// RunPlan, the coordinator's plan as pure logic with an explicit clock, and its persistence
// CoordinatorState: groups and slots, dispatch limits, refills, reissue after silence, a
// timeout or a rejection, the learner that is followed, the iteration boundary, and a
// state that round-trips and refuses another run's.
#include <gtest/gtest.h>

#include <set>

#include "actor/sim/init_states.h"
#include "coordinator/coordinator_state.h"
#include "coordinator/run_plan.h"
#include "lcmtypes/finished_group.h"

namespace evolve {
namespace {

using Clock = RunPlan::Clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

TttConfig Config() {
  TttConfig c;
  c.suite = "object";
  c.tasks = {0, 3};
  c.iterations = 2;
  c.group = 3;
  c.refills = 1;
  c.jobs_per_actor = 2;
  c.actor_timeout_s = 3;
  c.job_timeout_s = 60;
  c.synchronous = false;  // the asynchronous pipeline; SynchronousTest below covers the other
  return c;
}

learner_status_t Status(const std::string& sender, int64_t version) {
  learner_status_t s{};
  s.run_id = "r";
  s.sender = sender;
  s.weight_version = version;
  return s;
}

void AddDone(learner_status_t* s, int64_t group, bool used, double reward_sum, int rollouts, int64_t version) {
  AppendFinished(s, {group, used, reward_sum, rollouts, 10, version, 0, 0});
}

// A plan for Config() with its first iteration started at t0.
class RunPlanTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(plan.MaybeStartIteration(t0)); }
  const TttConfig c = Config();
  RunPlan plan{c, "r", "coordinator-x-1"};
  const Clock::time_point t0 = Clock::now();
};

TEST_F(RunPlanTest, GroupsPerTaskDispatchedWithinTheLimitsOnceALearnerIsHeard) {
  EXPECT_EQ(plan.queued(), 6u) << "two tasks, G = 3";
  plan.ActorHeard("actor-a", false, t0);
  plan.ActorHeard("actor-b", false, t0);
  EXPECT_TRUE(plan.Dispatch(t0, 1).empty()) << "no learner heard yet: nothing to run on";
  ASSERT_TRUE(plan.LearnerStatus(Status("learner-1", 3), t0));
  const auto jobs = plan.Dispatch(t0, 1);
  ASSERT_EQ(jobs.size(), 4u) << "jobs_per_actor 2, two actors";
  std::map<std::string, int> per_actor;
  std::set<int64_t> seqs;
  for (const job_t& j : jobs) {
    ++per_actor[j.target];
    seqs.insert(j.seq);
    EXPECT_EQ(j.weight_version, 2) << "the newest weights but one";
    EXPECT_GE(static_cast<uint64_t>(j.init_seed), SeedRangeBase(SeedUse::kTtt)) << "a test-time init state";
    EXPECT_EQ(j.reward_mode, "interval");
    EXPECT_EQ(j.horizon, plan.MaxHorizonOf(0));
  }
  EXPECT_EQ(per_actor["actor-a"], 2);
  EXPECT_EQ(per_actor["actor-b"], 2);
  EXPECT_EQ(seqs.size(), 4u);
  EXPECT_TRUE(plan.Dispatch(t0, 1).empty()) << "both actors at their limit";
  EXPECT_EQ(plan.jobs_issued(), 4);
}

// An actor stepping several environments in lockstep (envs_per_actor) is handed that many
// more jobs: jobs_per_actor + envs_per_actor - 1, consecutive ones of the queue, so that
// members of one group (one task) reach it together.
TEST(RunPlanLockstep, AnActorSteppingSeveralEnvironmentsHoldsThatManyMoreJobsOfOneGroup) {
  TttConfig c = Config();
  c.envs_per_actor = 3;
  EXPECT_EQ(c.JobsHeldPerActor(), 4);
  RunPlan plan{c, "r", "coordinator-x-1"};
  const Clock::time_point t0 = Clock::now();
  ASSERT_TRUE(plan.MaybeStartIteration(t0));
  plan.ActorHeard("actor-a", false, t0);
  ASSERT_TRUE(plan.LearnerStatus(Status("learner-1", 3), t0));
  const auto jobs = plan.Dispatch(t0, 1);
  ASSERT_EQ(jobs.size(), 4u) << "jobs_per_actor 2 + envs_per_actor 3 - 1";
  for (int k = 0; k < 3; ++k) EXPECT_EQ(jobs[k].group_id, jobs[0].group_id) << "a group's members, in order";
  EXPECT_NE(jobs[3].group_id, jobs[0].group_id);
}

TEST_F(RunPlanTest, DroppedGroupsAreRefilledThenTheIterationReportsAndTheNextStarts) {
  plan.ActorHeard("actor-a", false, t0);
  plan.LearnerStatus(Status("learner-1", 0), t0);
  std::vector<job_t> all;
  for (int k = 0; k < 10; ++k) {
    auto j = plan.Dispatch(t0, 1);
    all.insert(all.end(), j.begin(), j.end());
    learner_status_t s = Status("learner-1", 0);
    for (const job_t& x : j) s.open_jobs.push_back(x.job_id);  // the learner holds them
    s.num_open = static_cast<int32_t>(s.open_jobs.size());
    plan.LearnerStatus(s, t0);
  }
  ASSERT_EQ(all.size(), 6u);
  std::set<int64_t> groups;
  for (const job_t& j : all) groups.insert(j.group_id);
  ASSERT_EQ(groups.size(), 2u);
  const int64_t g0 = *groups.begin(), g1 = *groups.rbegin();
  // Task 0's group is used; task 3's is dropped (equal rewards) and refilled once.
  learner_status_t s = Status("learner-1", 1);
  AddDone(&s, g0, true, 1.5, 3, 1);
  AddDone(&s, g1, false, 0.0, 3, 1);
  plan.LearnerStatus(s, t0);
  EXPECT_FALSE(plan.TakeFinishedIteration(t0)) << "the refill is still open";
  const auto refill = plan.Dispatch(t0, 1);
  ASSERT_EQ(refill.size(), 2u);
  EXPECT_NE(refill[0].group_id, g1);
  EXPECT_NE(refill[0].init_seed, all.back().init_seed) << "the refill starts from the next init state";
  const int64_t g2 = refill[0].group_id;
  learner_status_t s2 = Status("learner-1", 1);
  AddDone(&s2, g2, false, 3.0, 3, 1);  // dropped again: refills exhausted, the slot is resolved
  plan.LearnerStatus(s2, t0 + seconds(2));
  const auto m = plan.TakeFinishedIteration(t0 + seconds(2));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->iteration, 0);
  EXPECT_EQ(m->groups_used, 1);
  EXPECT_EQ(m->groups_dropped, 2);
  EXPECT_EQ(m->rollouts, 9);
  EXPECT_NEAR(m->mean_reward, 4.5 / 9, 1e-12);
  EXPECT_NEAR(m->seconds, 2.0, 1e-9);
  EXPECT_EQ(plan.iteration(), 1);
  EXPECT_FALSE(plan.finished());
  // Nothing left to hand out: the next (and last) iteration starts; none after it.
  ASSERT_TRUE(plan.MaybeStartIteration(t0 + seconds(2)));
  EXPECT_EQ(plan.queued(), 6u);
  plan.Dispatch(t0 + seconds(2), 3);
  plan.Dispatch(t0 + seconds(2), 3);
  EXPECT_FALSE(plan.MaybeStartIteration(t0 + seconds(2))) << "two iterations configured";
}

TEST(RunPlanSynchronous, TheNextIterationWaitsForTheReportAndSamplesWithTheWeightsItStartedWith) {
  TttConfig c = Config();
  c.synchronous = true;
  RunPlan plan{c, "r", "coordinator-x-1"};
  const Clock::time_point t0 = Clock::now();
  ASSERT_TRUE(plan.MaybeStartIteration(t0));
  plan.ActorHeard("actor-a", false, t0);
  plan.ActorHeard("actor-b", false, t0);
  plan.ActorHeard("actor-c", false, t0);
  ASSERT_TRUE(plan.LearnerStatus(Status("learner-1", 5), t0));
  auto jobs = plan.Dispatch(t0, 1);
  ASSERT_EQ(jobs.size(), 6u);
  for (const job_t& j : jobs) {
    EXPECT_EQ(j.weight_version, 5) << "the weights the iteration started with, not the newest but one";
    EXPECT_EQ(j.iteration, 0);
    EXPECT_EQ(j.attempt, 0);
  }
  EXPECT_FALSE(plan.MaybeStartIteration(t0)) << "nothing queued, but iteration 0 is not reported";
  std::set<int64_t> groups;
  for (const job_t& j : jobs) groups.insert(j.group_id);
  const int64_t g0 = *groups.begin(), g1 = *groups.rbegin();
  // Task 3's group dropped: the refill is an attempt 1 of iteration 0, at the same version
  // even though the learner has moved on (in a synchronous run it moves only at the end).
  learner_status_t s = Status("learner-1", 5);
  AddDone(&s, g1, false, 0.0, 3, 5);
  plan.LearnerStatus(s, t0);
  auto refill = plan.Dispatch(t0, 1);
  ASSERT_EQ(refill.size(), 3u);
  for (const job_t& j : refill) {
    EXPECT_EQ(j.weight_version, 5);
    EXPECT_EQ(j.iteration, 0);
    EXPECT_EQ(j.attempt, 1);
  }
  // The learner applies the iteration's two used groups together: versions 6 and 7.
  learner_status_t s2 = Status("learner-1", 7);
  AddDone(&s2, g1, false, 0.0, 3, 5);
  AddDone(&s2, g0, true, 1.5, 3, 6);
  AddDone(&s2, refill[0].group_id, true, 1.0, 3, 7);
  plan.LearnerStatus(s2, t0);
  EXPECT_FALSE(plan.MaybeStartIteration(t0)) << "reported only by TakeFinishedIteration";
  const auto m = plan.TakeFinishedIteration(t0);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->weight_version, 7);
  ASSERT_TRUE(plan.MaybeStartIteration(t0));
  jobs = plan.Dispatch(t0, 1);
  ASSERT_FALSE(jobs.empty());
  for (const job_t& j : jobs) {
    EXPECT_EQ(j.weight_version, 7) << "every update of iteration 0 applied";
    EXPECT_EQ(j.iteration, 1);
  }
}

TEST_F(RunPlanTest, SilentActorsTimedOutJobsAndRejectionsAreReissued) {
  std::vector<int64_t> cancelled;
  plan.set_on_cancel([&](int64_t seq) { cancelled.push_back(seq); });
  plan.ActorHeard("actor-a", false, t0);
  plan.ActorHeard("actor-b", false, t0);
  plan.LearnerStatus(Status("learner-1", 0), t0);
  const auto first = plan.Dispatch(t0, 1);
  ASSERT_EQ(first.size(), 4u);
  // actor-b goes silent; actor-a keeps beating.
  plan.ActorHeard("actor-a", false, t0 + seconds(4));
  plan.CheckLiveness(t0 + seconds(4));
  EXPECT_EQ(plan.actors_lost(), 1);
  EXPECT_EQ(plan.jobs_reissued(), 2);
  EXPECT_EQ(cancelled.size(), 2u) << "the silent actor's jobs are no longer retransmitted";
  EXPECT_EQ(plan.actors_live(), 1);
  // A rejection (a stale rollout) reissues that job once per rejection.
  learner_status_t s = Status("learner-1", 0);
  const job_t& a_job = first[0].target == "actor-a" ? first[0] : first[1];
  s.rejected_jobs = {a_job.job_id};
  s.num_rejected = 1;
  plan.LearnerStatus(s, t0 + seconds(4));
  plan.LearnerStatus(s, t0 + seconds(4));  // the same list again: already handled
  EXPECT_EQ(plan.jobs_reissued(), 3);
  // A job unfinished past job_timeout_s is reissued.
  const auto again = plan.Dispatch(t0 + seconds(5), 2);
  EXPECT_FALSE(again.empty());
  plan.ActorHeard("actor-a", false, t0 + seconds(70));
  plan.CheckLiveness(t0 + seconds(70));
  EXPECT_GT(plan.jobs_reissued(), 3);
}

TEST_F(RunPlanTest, OneLearnerIsFollowedAndASilentOneReplaced) {
  ASSERT_TRUE(plan.LearnerStatus(Status("learner-1", 2), t0));
  EXPECT_FALSE(plan.LearnerStatus(Status("learner-rogue", 1000), t0 + seconds(1)));
  EXPECT_EQ(plan.foreign_sender(), 1);
  EXPECT_EQ(plan.learner_version(), 2) << "the second learner's version is ignored";
  EXPECT_TRUE(plan.LearnerStatus(Status("learner-2", 2), t0 + seconds(7))) << "the first silent for 6 s: replaced";
}

TEST(CoordinatorState, RoundTripsRefusesAnotherRunAndClosesReportedIterations) {
  const TttConfig c = Config();
  RunPlan plan(c, "r", "coordinator-x-1");
  const auto t0 = Clock::now();
  plan.MaybeStartIteration(t0);
  plan.ActorHeard("actor-a", false, t0);
  plan.LearnerStatus(Status("learner-1", 0), t0);
  plan.Dispatch(t0, 1);
  const nlohmann::json state = CoordinatorState::Encode(plan);
  RunPlan back(c, "r", "coordinator-x-2");
  std::string error;
  ASSERT_TRUE(CoordinatorState::Decode(state, "state.json", &back, &error)) << error;
  EXPECT_EQ(CoordinatorState::Encode(back), state);
  EXPECT_EQ(back.queued(), 6u) << "every job of an unfinished group is handed out again";
  RunPlan other(c, "another_run", "coordinator-x-3");
  EXPECT_FALSE(CoordinatorState::Decode(state, "state.json", &other, &error));
  EXPECT_NE(error.find("belongs to run 'r', not to this run 'another_run'"), std::string::npos) << error;
  nlohmann::json broken = state;
  broken["groups"][0][1] = 7;  // a group of an iteration that is not open
  RunPlan bad(c, "r", "coordinator-x-4");
  EXPECT_FALSE(CoordinatorState::Decode(broken, "state.json", &bad, &error));
  EXPECT_NE(error.find("not open"), std::string::npos) << error;
  // metrics.jsonl already has iteration 0's line (the stop came before the state write).
  CoordinatorState::CloseReported("{\"iteration\": 0}\n{\"itera", &back);
  EXPECT_EQ(back.iteration(), 1);
  EXPECT_EQ(back.queued(), 0u);
}

}  // namespace
}  // namespace evolve
