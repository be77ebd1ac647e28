// ReplayCache: the audit's file of rollouts already replayed (a fake outcome per rollout:
// the file's logic, not the simulator, is under test here; DistributedTest audits a real run
// with and without the file).

#include "actor/replay_cache.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace evolve {
namespace {

RolloutLogEntry Entry(int64_t job) {
  RolloutLogEntry e;
  e.job_id = job;
  e.suite = "long";
  e.task = 3;
  e.init_seed = 1000 + job;
  e.steps = 2;
  e.clamped_actions = 0;
  e.action_tokens = std::vector<int>(56, static_cast<int>(job % 256));
  return e;
}

ReplayOutcome Outcome(double progress) {
  ReplayOutcome o;
  o.success_any = progress > 0.5;
  o.success_end = false;
  o.final_progress = progress;
  o.first_success_step = progress > 0.5 ? 1 : -1;
  o.steps = 2;
  o.unstable = false;
  o.state_hash = 0xfedcba9876543210ull;
  return o;
}

std::string TempPath(const char* name) { return ::testing::TempDir() + name + std::to_string(getpid()) + ".jsonl"; }

TEST(ReplayCache, TheDigestCoversEverythingTheReplayDependsOn) {
  const RolloutLogEntry e = Entry(7);
  const uint64_t d = ReplayCache::Digest(e);
  EXPECT_EQ(ReplayCache::Digest(Entry(7)), d);
  RolloutLogEntry other = e;
  other.action_tokens[55] ^= 1;
  EXPECT_NE(ReplayCache::Digest(other), d) << "one action bin";
  other = e;
  other.steps = 1;
  EXPECT_NE(ReplayCache::Digest(other), d) << "steps";
  other = e;
  other.init_seed += 1;
  EXPECT_NE(ReplayCache::Digest(other), d) << "init seed";
  other = e;
  other.clamped_actions = -1;
  EXPECT_NE(ReplayCache::Digest(other), d) << "whether the limits clamp";
  other = e;
  other.suite = "goal";
  EXPECT_NE(ReplayCache::Digest(other), d) << "suite";
  other = e;
  other.reward = 0.9;
  other.weight_version = 12;
  EXPECT_EQ(ReplayCache::Digest(other), d) << "what the replay does not read";
}

TEST(ReplayCache, OutcomesComeBackBitForBitFromTheFile) {
  const std::string path = TempPath("replays_roundtrip");
  std::remove(path.c_str());
  std::string error;
  {
    ReplayCache c;
    ASSERT_TRUE(c.Open(path, &error)) << error;
    EXPECT_EQ(c.size(), 0u) << "no file: an empty cache";
    c.Append(Entry(1), Outcome(0.1 + 0.2));  // not a short decimal
    c.Append(Entry(2), Outcome(0.75));
  }
  ReplayCache c;
  ASSERT_TRUE(c.Open(path, &error)) << error;
  EXPECT_EQ(c.size(), 2u);
  EXPECT_EQ(c.skipped(), 0);
  const ReplayOutcome* one = c.Find(Entry(1));
  ASSERT_NE(one, nullptr);
  EXPECT_EQ(one->final_progress, 0.1 + 0.2);
  EXPECT_EQ(one->state_hash, 0xfedcba9876543210ull);
  EXPECT_FALSE(one->success_any);
  ASSERT_NE(c.Find(Entry(2)), nullptr);
  EXPECT_TRUE(c.Find(Entry(2))->success_any);
  EXPECT_EQ(c.Find(Entry(3)), nullptr) << "never replayed";
  RolloutLogEntry changed = Entry(2);
  changed.steps = 1;
  EXPECT_EQ(c.Find(changed), nullptr) << "the same job id, another rollout: replayed again";
  std::remove(path.c_str());
}

TEST(ReplayCache, ATornLastLineIsSkippedAndTheNextEntryStartsALineOfItsOwn) {
  const std::string path = TempPath("replays_torn");
  std::remove(path.c_str());
  std::string error;
  {
    ReplayCache c;
    ASSERT_TRUE(c.Open(path, &error)) << error;
    c.Append(Entry(1), Outcome(0.25));
  }
  {
    std::ofstream f(path, std::ios::app);
    f << "not json\n{\"job\": 2, \"digest\": 5, \"succ";  // garbage, then a line cut off by a kill
  }
  {
    ReplayCache c;
    ASSERT_TRUE(c.Open(path, &error)) << error;
    EXPECT_EQ(c.size(), 1u);
    EXPECT_EQ(c.skipped(), 2);
    c.Append(Entry(3), Outcome(0.5));
  }
  ReplayCache c;
  ASSERT_TRUE(c.Open(path, &error)) << error;
  EXPECT_EQ(c.size(), 2u);
  EXPECT_EQ(c.skipped(), 2) << "the entry after the torn line is whole";
  EXPECT_NE(c.Find(Entry(3)), nullptr);
  std::remove(path.c_str());
}

TEST(ReplayCache, AFileThatCannotBeWrittenIsAnError) {
  ReplayCache c;
  std::string error;
  EXPECT_FALSE(c.Open("/proc/no/such/replays.jsonl", &error));
  EXPECT_NE(error.find("/proc/no/such/replays.jsonl"), std::string::npos) << error;
}

}  // namespace
}  // namespace evolve
