// RolloutLog: lines that round-trip, a torn last line skipped, a rollout accepted again
// after a resume kept once, malformed lines named, and a failed write counted, not fatal.
#include "learner/rollout_log.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace evolve {
namespace {

RolloutLogEntry Entry(int64_t job, double reward) {
  RolloutLogEntry e;
  e.job_id = job;
  e.group_id = job / 8;
  e.member = static_cast<int>(job % 8);
  e.suite = "object";
  e.task = 3;
  e.init_seed = 3000000 + job;
  e.weight_version = 2;
  e.learner_version = 3;
  e.temperature = 1.6f;
  e.reward = reward;
  e.reward_mode = "interval";
  e.critic_calls = 7;
  e.steps = 13;
  e.unstable = job == 2;
  for (int i = 0; i < 112; ++i) e.action_tokens.push_back((i * 37 + static_cast<int>(job)) % 256);
  return e;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + std::to_string(getpid()) + ".jsonl")).string();
}

TEST(RolloutLog, LinesRoundTripAndTheLastOfAJobWins) {
  const std::string path = TempPath("rlog");
  std::filesystem::remove(path);
  {
    RolloutLog log(path);
    log.Append(Entry(1, 0.25));
    log.Append(Entry(2, 0.5));
    log.Append(Entry(1, 0.75));  // accepted again after a resume
    EXPECT_EQ(log.written(), 3);
  }
  {
    std::ofstream torn(path, std::ios::app);
    torn << R"({"job_id": 9, "gro)";  // a crash in the middle of a line
  }
  std::vector<RolloutLogEntry> read;
  int torn = 0;
  std::string error;
  ASSERT_TRUE(RolloutLog::Read(path, &read, &torn, &error)) << error;
  std::filesystem::remove(path);
  EXPECT_EQ(torn, 1);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].job_id, 1);
  EXPECT_EQ(read[0].reward, 0.75);
  const RolloutLogEntry want = Entry(2, 0.5);
  EXPECT_EQ(read[1].action_tokens, want.action_tokens);
  EXPECT_EQ(read[1].init_seed, want.init_seed);
  EXPECT_EQ(read[1].temperature, want.temperature);
  EXPECT_TRUE(read[1].unstable);
  EXPECT_EQ(read[1].steps, 13);
}

TEST(RolloutLog, MalformedLinesAreNamed) {
  RolloutLogEntry e;
  std::string error;
  EXPECT_FALSE(RolloutLog::Parse("[1, 2]", &e, &error));
  std::string line = RolloutLog::Format(Entry(4, 0.1));
  const size_t at = line.find("\"actions\":\"") + 11;
  std::string bad = line;
  bad[at] = 'x';
  EXPECT_FALSE(RolloutLog::Parse(bad, &e, &error));
  EXPECT_NE(error.find("hex"), std::string::npos) << error;
  bad = line;
  bad.erase(bad.find("\"steps\""), 11);
  EXPECT_FALSE(RolloutLog::Parse(bad, &e, &error)) << bad;
  const std::string path = TempPath("rlog_bad");
  { std::ofstream(path) << line << "\n" << "nonsense\n"; }
  std::vector<RolloutLogEntry> read;
  int torn = 0;
  EXPECT_FALSE(RolloutLog::Read(path, &read, &torn, &error));
  std::filesystem::remove(path);
  EXPECT_NE(error.find(":2:"), std::string::npos) << error;
  EXPECT_FALSE(RolloutLog::Read("/nonexistent/rollouts.jsonl", &read, &torn, &error));
}

TEST(RolloutLog, AFullDiskIsCountedNotFatal) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  RolloutLog log("/dev/full");
  log.Append(Entry(1, 0.5));
  log.Append(Entry(2, 0.5));
  EXPECT_EQ(log.written(), 0);
  EXPECT_EQ(log.failed(), 2);
}

}  // namespace
}  // namespace evolve
