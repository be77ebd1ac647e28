// The scripted experts succeed on a sample of tasks covering every skill.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "actor/sim/expert_recorder.h"
#include "actor/sim/goal_oracle.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scripted_expert.h"
#include "actor/sim/suites.h"
#include "tests/actor/sim/test_env.h"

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

// The recorded label is the planner's command; the executed action differs from it only by
// the execution noise on the three position dimensions (DART-style demonstrations).
TEST(Expert, RecordsItsCommandBesideTheNoisyExecutedAction) {
  auto env = testing::MakeEnv("goal", 1, 32);
  ASSERT_NE(env, nullptr);
  std::string error;
  auto renderer = SceneRenderer::Create(env->model(), 32, &error);
  ASSERT_NE(renderer, nullptr) << error;
  Demo demo;
  const auto out = RecordExpertEpisode(*env, renderer.get(), InitSeed(SeedUse::kDemo, 77), 5, &demo);
  ASSERT_TRUE(out.success);
  const int n = demo.num_samples();
  ASSERT_EQ(demo.expert_actions.size(), static_cast<size_t>(n) * 7);
  double pos_diff = 0.0, other_diff = 0.0;
  int unsaturated = 0;
  for (int t = 0; t < n; ++t)
    for (int i = 0; i < 7; ++i) {
      const double c = demo.expert_actions[t * 7 + i], a = demo.actions[t * 7 + i];
      ASSERT_LE(std::abs(c), 1.0);
      if (i >= 3) {
        other_diff = std::max(other_diff, std::abs(c - a));
      } else if (std::abs(c) < 0.5) {
        pos_diff += (c - a) * (c - a);
        ++unsaturated;
      }
    }
  EXPECT_EQ(other_diff, 0.0) << "rotation and gripper carry no noise";
  ASSERT_GT(unsaturated, 20);
  const double noise_std = std::sqrt(pos_diff / unsaturated);
  EXPECT_NEAR(noise_std, ScriptedExpert::Options().action_noise, 0.02) << "the label is the command before noise";
}

// Runs a retrying (or not) expert on object's task 0 and puts the object back where it
// started as soon as its placement succeeds: the placement is undone.
struct UndoneRun {
  bool success = false;
  int skill_runs = 0;
  bool undone = false;
};
UndoneRun RunWithPlacementUndone(int retries) {
  auto env = testing::MakeEnv("object", 0);
  UndoneRun out;
  if (!env) return out;
  env->Reset(InitSeed(SeedUse::kDemo, 501));
  const std::string obj = env->task().plan[0].object;
  const auto start = env->BodyPos(obj);
  ScriptedExpert::Options o;
  o.retries = retries;
  ScriptedExpert expert(*env, 3, o);
  for (int t = 0; t < env->task().max_steps && !out.success; ++t) {
    env->Step(expert.Act());
    if (!out.undone && TaskSucceeded(*env)) {
      env->SetObjectPosition(obj, start);
      out.undone = true;
      continue;
    }
    out.success = out.undone && TaskSucceeded(*env);
  }
  out.skill_runs = expert.skill_runs();
  return out;
}

TEST(Expert, RetriesASubGoalThatWasUndone) {
  const UndoneRun retrying = RunWithPlacementUndone(1);
  ASSERT_TRUE(retrying.undone);
  EXPECT_TRUE(retrying.success);
  EXPECT_EQ(retrying.skill_runs, 2) << "the pick-place ran again";
  const UndoneRun once = RunWithPlacementUndone(0);
  ASSERT_TRUE(once.undone);
  EXPECT_FALSE(once.success) << "without retries the expert stops after its plan";
  EXPECT_EQ(once.skill_runs, 1);
}

TEST(Expert, SkipsASubGoalThatAlreadyHolds) {
  // long's task 4: the white mug is put on the left plate before the expert starts.
  auto env = testing::MakeEnv("long", 4);
  ASSERT_NE(env, nullptr);
  env->Reset(InitSeed(SeedUse::kDemo, 502));
  const auto plate = env->BodyPos("left_plate");
  const auto mug = env->ObjectHalf("white_mug");
  env->SetObjectPosition("white_mug", {plate[0], plate[1], plate[2] + env->ObjectHalf("left_plate")[2] + mug[2] + 0.002});
  Action still{};
  still[6] = -1;
  for (int t = 0; t < 20; ++t) env->Step(still);
  ASSERT_TRUE(PredicateHolds(env->task().goal[0], *env));
  ASSERT_FALSE(PredicateHolds(env->task().goal[1], *env));
  ScriptedExpert::Options o;
  o.retries = 1;
  ScriptedExpert retrying(*env, 4, o);
  retrying.Act();
  EXPECT_EQ(retrying.skill_index(), 1u) << "the first sub-goal holds: the expert starts on the second";
  ScriptedExpert in_order(*env, 4);
  in_order.Act();
  EXPECT_EQ(in_order.skill_index(), 0u);
}

TEST(Expert, ARetryingExpertKeepsAnObjectAlreadyInTheGrasp) {
  // The expert carries object's task 0 until it has lifted the object; a new expert then
  // takes over. One that retries lifts and carries on; one that does not starts its pick
  // over (which opens the hand first).
  auto env = testing::MakeEnv("object", 0);
  ASSERT_NE(env, nullptr);
  env->Reset(InitSeed(SeedUse::kDemo, 503));
  const std::string obj = env->task().plan[0].object;
  EXPECT_FALSE(env->Grasped(obj));
  ScriptedExpert first(*env, 6);
  int lifting = 0;
  for (int t = 0; t < env->task().max_steps && lifting < 5; ++t) {
    env->Step(first.Act());
    if (first.phase_name() == "pick:lift") ++lifting;
  }
  ASSERT_EQ(lifting, 5);
  EXPECT_TRUE(env->Grasped(obj)) << "both fingers on the object while it is lifted";
  ScriptedExpert::Options o;
  o.retries = 1;
  ScriptedExpert resuming(*env, 7, o);
  const Action a = resuming.Act();
  EXPECT_EQ(resuming.phase_name(), "pick:lift");
  EXPECT_EQ(a[6], 1.0) << "the hand stays closed";
  ScriptedExpert restarting(*env, 7);
  EXPECT_EQ(restarting.Act()[6], -1.0);
  EXPECT_EQ(restarting.phase_name(), "pick:rise");
}

TEST(Expert, RetriesAreRefusedWithoutOnePredicatePerSkill) {
  auto env = testing::MakeEnv("object", 0);
  ASSERT_NE(env, nullptr);
  ScriptedExpert::Options o;
  o.retries = -1;
  EXPECT_THROW(ScriptedExpert(*env, 1, o), std::invalid_argument);
  o.retries = 1;
  o.plan = env->task().plan;  // a replaced plan, even an equal one, has no predicates of its own
  try {
    ScriptedExpert expert(*env, 1, o);
    FAIL() << "a replaced plan with retries was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1 skills and 1 predicates"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace evolve
