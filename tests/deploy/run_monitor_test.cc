// RunMonitor's per-iteration curves (the "history" of evolve monitor) come from fields of
// the messages themselves, so a listener that heard the run's messages in another order, or
// lost some of the lossy republished ones, shows the same curves: what a log played back
// after the run must show (distributed_test's ALoggedRunPlayedBack... checks it end to end).
#include "deploy/evolve/run_monitor.h"

#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "lcmtypes/finished_group.h"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"

namespace evolve::cli {
namespace {

const char kRun[] = "r1";

stage_t Stage(int64_t utime, int iteration, int64_t iteration_utime, bool done = false) {
  stage_t s{};
  s.utime = utime;
  s.run_id = kRun;
  s.iteration = iteration;
  s.iteration_utime = iteration_utime;
  s.horizon = 72;
  s.done = done;
  return s;
}

struct Group {
  int64_t id;
  int iteration;
  int64_t done_utime;
  double reward_sum;
  int rollouts, critic_calls;
};

// A status listing `groups` (the learner's window of finished groups).
learner_status_t Status(int64_t utime, const std::vector<Group>& groups) {
  learner_status_t s{};
  s.utime = utime;
  s.run_id = kRun;
  s.sender = "learner-h-1";
  for (const Group& g : groups)
    AppendFinished(&s, {g.id, true, g.reward_sum, g.rollouts, g.critic_calls, g.id, g.iteration, g.done_utime});
  return s;
}

// The history a monitor shows after hearing `publish`'s messages on an in-process LCM.
nlohmann::json HistoryAfter(const std::function<void(lcm::LCM*)>& publish) {
  lcm::LCM lcm("memq://");
  EXPECT_TRUE(lcm.good());
  RunMonitor monitor(&lcm, kRun, 10.0);
  publish(&lcm);
  while (lcm.handleTimeout(0) > 0) {
  }
  return monitor.Snapshot()["runs"][kRun]["history"];
}

// Two iterations: 0 starts at t = 1 s, its groups finish at 2 and 3 s; 1 starts at 3.5 s,
// its group finishes at 5.5 s.
const Group g1{1, 0, 2000000, 4.0, 8, 80}, g2{2, 0, 3000000, 2.0, 8, 40}, g3{3, 1, 5500000, 6.0, 8, 100};

// The run's messages in the order they were sent, none lost.
void PublishInOrder(lcm::LCM* l) {
  PublishSigned(l, RunChannel(kRun, "STAGE"), Stage(1000000, 0, 1000000));
  PublishSigned(l, RunChannel(kRun, "STATUS"), Status(2000000, {g1}));
  PublishSigned(l, RunChannel(kRun, "STATUS"), Status(3000000, {g1, g2}));
  PublishSigned(l, RunChannel(kRun, "STAGE"), Stage(3500000, 1, 3500000));
  PublishSigned(l, RunChannel(kRun, "STATUS"), Status(5500000, {g1, g2, g3}));
  PublishSigned(l, RunChannel(kRun, "STAGE"), Stage(5600000, 2, 5600000, true));
}

TEST(RunMonitor, HistoryTakesIterationAndTimesFromTheMessages) {
  const nlohmann::json h = HistoryAfter(PublishInOrder);
  ASSERT_EQ(h.size(), 2u) << h.dump();
  EXPECT_EQ(h[0]["iteration"], 0);
  EXPECT_EQ(h[0]["rollouts"], 16);
  EXPECT_EQ(h[0]["critic_calls"], 120);
  EXPECT_DOUBLE_EQ(h[0]["mean_reward"].get<double>(), 6.0 / 16);
  EXPECT_DOUBLE_EQ(h[0]["rollouts_per_s"].get<double>(), 16 / 2.0);  // 1 s to 3 s
  EXPECT_EQ(h[1]["iteration"], 1);
  EXPECT_EQ(h[1]["rollouts"], 8);
  EXPECT_DOUBLE_EQ(h[1]["rollouts_per_s"].get<double>(), 8 / 2.0);  // 3.5 s to 5.5 s
}

TEST(RunMonitor, HistoryIsTheSameWhateverTheOrderAndWhateverWasLost) {
  const nlohmann::json in_order = HistoryAfter(PublishInOrder);
  // The first stage of each iteration lost (a republished one arrives later, after the
  // statuses), the status that first listed group 2 lost (the next lists it again), and
  // the last status heard before the stage that starts iteration 1.
  const nlohmann::json shuffled = HistoryAfter([](lcm::LCM* l) {
    PublishSigned(l, RunChannel(kRun, "STATUS"), Status(2000000, {g1}));
    PublishSigned(l, RunChannel(kRun, "STATUS"), Status(5500000, {g1, g2, g3}));
    PublishSigned(l, RunChannel(kRun, "STAGE"), Stage(4500000, 1, 3500000));
    PublishSigned(l, RunChannel(kRun, "STAGE"), Stage(2500000, 0, 1000000));
    PublishSigned(l, RunChannel(kRun, "STAGE"), Stage(5600000, 2, 5600000, true));
  });
  EXPECT_EQ(shuffled, in_order) << shuffled.dump() << "\n" << in_order.dump();
}

TEST(RunMonitor, HistoryWithoutAStageSpansTheIterationsGroups) {
  // A listener that heard no stage at all still draws the curves: each iteration from its
  // first group's finish to its last (0 when there is one group only).
  const nlohmann::json h = HistoryAfter([](lcm::LCM* l) {
    PublishSigned(l, RunChannel(kRun, "STATUS"), Status(5500000, {g1, g2, g3}));
  });
  ASSERT_EQ(h.size(), 2u) << h.dump();
  EXPECT_DOUBLE_EQ(h[0]["rollouts_per_s"].get<double>(), 16 / 1.0);
  EXPECT_DOUBLE_EQ(h[1]["rollouts_per_s"].get<double>(), 0.0);
}

}  // namespace
}  // namespace evolve::cli
