// The scripted experts succeed on a sample of tasks covering every skill.
#include <gtest/gtest.h>

#include "actor/expert_recorder.h"
#include "actor/init_states.h"
#include "actor/suites.h"

namespace evolve {
namespace {

struct Case {
  const char* suite;
  int task;
};

class ExpertTest : public ::testing::TestWithParam<Case> {};

TEST_P(ExpertTest, SucceedsOnMostDemoInitStates) {
  const Case c = GetParam();
  std::string error;
  auto env = SimEnv::Create(FindTask(c.suite, c.task), &error);
  ASSERT_NE(env, nullptr) << error;
  const int kEpisodes = 8;
  int ok = 0;
  for (int k = 0; k < kEpisodes; ++k) {
    const uint64_t seed = InitSeed(SeedUse::kDemo, 500 + k);
    ok += RecordExpertEpisode(*env, nullptr, seed, seed, nullptr).success;
  }
  EXPECT_GE(ok, kEpisodes - 1) << c.suite << " " << c.task;
}

// pick-place on/in, open drawer, push, turn on, chained long tasks with close and turn-on.
INSTANTIATE_TEST_SUITE_P(Sample, ExpertTest,
                         ::testing::Values(Case{"spatial", 4}, Case{"object", 3}, Case{"goal", 0}, Case{"goal", 5},
                                           Case{"goal", 7}, Case{"long", 2}, Case{"long", 3}),
                         [](const auto& info) { return std::string(info.param.suite) + std::to_string(info.param.task); });

TEST(Expert, RecordingIsDeterministic) {
  std::string error;
  auto env = SimEnv::Create(FindTask("object", 1), &error);
  const auto a = RecordExpertEpisode(*env, nullptr, 1000123, 9, nullptr);
  const auto qa = std::vector<double>(env->data()->qpos, env->data()->qpos + env->model()->nq);
  const auto b = RecordExpertEpisode(*env, nullptr, 1000123, 9, nullptr);
  const auto qb = std::vector<double>(env->data()->qpos, env->data()->qpos + env->model()->nq);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(qa, qb);
}

}  // namespace
}  // namespace evolve
