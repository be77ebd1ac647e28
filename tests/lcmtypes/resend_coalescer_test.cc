// ResendCoalescer: many requests for one weight version become at most one re-broadcast of
// their union per interval; and through a real LearnerNode over udpm://: 50 resend
// requests inside 100 ms cause at most one re-broadcast of each chunk.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
#include <set>
#include <thread>

#include "evolve/chunk_t.hpp"
#include "evolve/resend_t.hpp"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/resend_coalescer.h"
#include "lcmtypes/typed_subscription.h"
#include "learner/learner_node.h"

namespace evolve {
namespace {

using Clock = ResendCoalescer::Clock;
using std::chrono::milliseconds;

TEST(ResendCoalescer, OneRebroadcastOfTheUnionPerInterval) {
  ResendCoalescer c(0.1);
  const auto t0 = Clock::now();
  auto at = [&](int ms) { return t0 + milliseconds(ms); };
  std::vector<int> idx;
  EXPECT_FALSE(c.Due(t0, &idx)) << "nothing asked";
  c.NewVersion(3, 10, t0);
  // 50 requests from 200 to 290 ms: one window opened by the first.
  for (int k = 0; k < 50; ++k) c.Request(3, {k % 4, 7, 99, -1}, at(200 + 2 * k));  // out of range: ignored
  EXPECT_FALSE(c.Due(at(250), &idx)) << "the window opened at 200 ms is still gathering";
  ASSERT_TRUE(c.Due(at(300), &idx));
  EXPECT_EQ(idx, (std::vector<int>{0, 1, 2, 3, 7}));
  EXPECT_FALSE(c.Due(at(350), &idx)) << "answered: nothing pending";
  c.Request(3, {5}, at(320));
  EXPECT_FALSE(c.Due(at(390), &idx)) << "within an interval of the last re-broadcast";
  ASSERT_TRUE(c.Due(at(420), &idx));
  EXPECT_EQ(idx, std::vector<int>{5});
  c.Request(2, {1}, at(600));  // an older version: the newest, whole
  ASSERT_TRUE(c.Due(at(700), &idx));
  EXPECT_EQ(idx.size(), 10u);
  c.NewVersion(4, 10, at(800));
  c.Request(4, {1}, at(800));
  c.NewVersion(5, 10, at(801));
  EXPECT_FALSE(c.Due(at(2000), &idx)) << "a new broadcast voids what was pending";
  EXPECT_EQ(c.requests(), 53);
  EXPECT_EQ(c.rebroadcasts(), 3);
}

TEST(ResendCoalescer, FiftyRequestsToALearnerCauseAtMostOneRebroadcastOfEachChunk) {
  const std::string url = "udpm://239.255.76.89:7789?ttl=0&recv_buf_size=16777216";
  lcm::LCM learner_lcm(url), test_lcm(url);
  ASSERT_TRUE(learner_lcm.good() && test_lcm.good());
  VlaPolicy policy(VlaPolicy::Config{64, 16});
  nn::Vec params;
  policy.Init(&params, 1);
  LearnerNodeOptions o;
  o.run_id = "resend_test";
  o.sender = "learner-test-1";
  o.chunk_bytes = 20000;
  o.pace_bytes_per_s = 50e6;
  o.heartbeat_period_s = 10;
  o.resend_interval_s = 0.3;  // the 50 requests below take about 100 ms
  LearnerNode node(&learner_lcm, policy, params, o);
  std::map<int, int> received;
  long malformed = 0;
  TypedSubscription<chunk_t> weights(
      &test_lcm, RunChannel(o.run_id, "WEIGHTS"), [&](const chunk_t& c) { ++received[c.index]; }, &malformed);
  std::atomic<bool> stop{false};
  std::thread serve([&] { node.Run([&] { return stop.load(); }); });
  // The first broadcast, whole: wait for its first chunk, then until the channel is quiet.
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (received.empty() && Clock::now() < deadline) test_lcm.handleTimeout(20);
  while (test_lcm.handleTimeout(300) > 0) {
  }
  const int chunks = static_cast<int>(received.size());
  ASSERT_GT(chunks, 10) << "the first weight set did not arrive";
  for (const auto& [i, n] : received) ASSERT_EQ(n, 1) << "chunk " << i << " before any request";
  // 50 actors' requests inside 100 ms, each for a few chunks, most overlapping.
  for (int k = 0; k < 50; ++k) {
    resend_t r{};
    r.run_id = o.run_id;
    r.sender = "actor-test-" + std::to_string(k);
    r.target = o.sender;
    r.kind = "weights";
    r.object_id = 0;
    r.missing = {k % 5, (k * 7) % chunks, chunks - 1};
    r.num_missing = static_cast<int32_t>(r.missing.size());
    PublishSigned(&test_lcm, RunChannel(o.run_id, "RESEND"), r);
    std::this_thread::sleep_for(milliseconds(1));
  }
  const auto until = Clock::now() + std::chrono::seconds(1);
  while (Clock::now() < until) test_lcm.handleTimeout(20);
  stop = true;
  serve.join();
  std::set<int> asked;
  for (int k = 0; k < 50; ++k) asked.insert({k % 5, (k * 7) % chunks, chunks - 1});
  for (const auto& [i, n] : received) {
    EXPECT_LE(n, 2) << "chunk " << i << " sent " << n - 1 << " times again (at most once)";
    if (!asked.count(i)) {
      EXPECT_EQ(n, 1) << "chunk " << i << " was never asked for";
    }
  }
  int again = 0;
  for (int i : asked) again += received[i] - 1;
  EXPECT_GE(again, 1) << "the requests were not answered at all";
  EXPECT_EQ(node.Counters().at("resends_served"), 50);
  EXPECT_EQ(node.Counters().at("resend_rebroadcasts"), 1);
}

}  // namespace
}  // namespace evolve
