// The critic's training failures: every kind made, labels that say the truth (a stall
// stays flat, a drop and a misplacement go back), frames and labels of equal length.
#include "actor/critic_failures.h"

#include <gtest/gtest.h>

#include <map>

#include "actor/sim/suites.h"

namespace evolve {
namespace {

SuiteSpec FirstTasks(const std::string& name, int n) {
  SuiteSpec s = FindSuite(name);
  s.tasks.resize(n);
  return s;
}

TEST(CriticFailures, EveryKindWithTruthfulLabels) {
  const SuiteSpec suite = FirstTasks("object", 1);
  int reported = 0;
  const auto made = BuildCriticFailures(suite, {.per_task = 8, .image = 32, .seed = 0}, [&](int, int) { ++reported; });
  ASSERT_EQ(made.size(), 8u);
  EXPECT_EQ(reported, 8);
  std::map<std::string, int> kinds;
  for (const auto& r : made) {
    ++kinds[r.kind];
    ASSERT_EQ(r.agentview.size(), r.progress.size());
    ASSERT_EQ(r.eye_in_hand.size(), r.progress.size());
    ASSERT_GE(r.frames(), 12);
    EXPECT_EQ(r.image, 32);
    EXPECT_EQ(r.agentview[0].size(), 32u * 32 * 3);
    EXPECT_EQ(r.instruction, suite.tasks[0].instruction);
    EXPECT_EQ(r.progress[0], 0.0f);
    float max_seen = 0;
    for (float p : r.progress) {
      EXPECT_GE(p, 0.0f);
      if (r.kind != "success") {
        EXPECT_LT(p, 1.0f) << r.kind << ": a failure never reaches full progress";
      }
      max_seen = std::max(max_seen, p);
    }
    const float last = r.progress.back();
    if (r.kind == "success") {
      // Finished, then 32 frames of the hold at full progress.
      for (int t = r.frames() - 32; t < r.frames(); ++t) EXPECT_EQ(r.progress[t], 1.0f) << "hold frame " << t;
      EXPECT_LT(r.progress[r.frames() - 34], 1.0f);
    } else if (r.kind == "stall") {
      // The last 30 frames at least are the stall: one value.
      for (int t = r.frames() - 30; t < r.frames(); ++t) EXPECT_EQ(r.progress[t], last) << "stall frame " << t;
      EXPECT_GT(last, 0.0f);
    } else {
      // A drop or a misplacement of the only skill sends the progress back to its start.
      EXPECT_EQ(last, 0.0f) << r.kind;
      EXPECT_GT(max_seen, 0.2f) << r.kind << " made some progress before failing";
    }
  }
  EXPECT_EQ(kinds["stall"], 2);
  EXPECT_EQ(kinds["drop"], 2);
  EXPECT_EQ(kinds["wrong-target"], 2);
  EXPECT_EQ(kinds["success"], 2);
}

TEST(CriticFailures, SameSeedSameRolloutsOtherSeedOthers) {
  const SuiteSpec suite = FirstTasks("object", 1);
  const auto a = BuildCriticFailures(suite, {.per_task = 2, .image = 16, .seed = 1}, nullptr);
  const auto b = BuildCriticFailures(suite, {.per_task = 2, .image = 16, .seed = 1}, nullptr);
  const auto c = BuildCriticFailures(suite, {.per_task = 2, .image = 16, .seed = 2}, nullptr);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(a[0].progress, b[0].progress);
  EXPECT_EQ(a[0].agentview, b[0].agentview);
  EXPECT_NE(a[0].agentview[0], c[0].agentview[0]) << "another seed starts from another init state";
}

TEST(CriticFailures, TasksWithoutPickPlaceOnlyStallAndSucceed) {
  // goal's "turn on the stove" has no object to drop or misplace.
  SuiteSpec suite = FindSuite("goal");
  std::vector<TaskSpec> keep;
  for (const auto& t : suite.tasks) {
    bool pick = false;
    for (const auto& s : t.plan) pick |= s.kind == SkillKind::kPickPlace;
    if (!pick) keep.push_back(t);
  }
  if (keep.empty()) GTEST_FAIL() << "goal has no task without pick-place; pick another suite for this test";
  keep.resize(1);
  suite.tasks = keep;
  const auto made = BuildCriticFailures(suite, {.per_task = 2, .image = 16, .seed = 0}, nullptr);
  ASSERT_EQ(made.size(), 2u);
  EXPECT_EQ(made[0].kind, "stall");
  EXPECT_EQ(made[1].kind, "success");
}

TEST(CriticFailures, TheWrongObjectMovesTheDecoyAndMakesNoProgress) {
  // spatial task 0: the other black bowl is the decoy; moved onto the plate instead, the
  // instructed task makes no progress, so every frame is labelled 0.
  const SuiteSpec suite = FirstTasks("spatial", 1);
  ASSERT_EQ(DecoyObject(suite.tasks[0], suite.tasks[0].plan[0]), "bowl_other");
  const auto made = BuildCriticFailures(suite, {.per_task = 5, .image = 16, .seed = 0, .wrong_object = true}, nullptr);
  ASSERT_EQ(made.size(), 5u);
  std::map<std::string, int> kinds;
  for (const auto& r : made) {
    ++kinds[r.kind];
    if (r.kind != "wrong-object") continue;
    ASSERT_GE(r.frames(), 40) << "the decoy is carried to the plate and released";
    for (float p : r.progress) EXPECT_EQ(p, 0.0f);
    // The scene changed: the decoy moved (its first and last frames differ).
    EXPECT_NE(r.agentview.front(), r.agentview.back());
  }
  EXPECT_EQ(kinds["wrong-object"], 1);
  EXPECT_EQ(kinds["stall"], 1);
  EXPECT_EQ(kinds["success"], 1);
  // Off (the default), the published kinds and draws: the same rollouts as before.
  const auto off = BuildCriticFailures(suite, {.per_task = 4, .image = 16, .seed = 0}, nullptr);
  for (const auto& r : off) EXPECT_NE(r.kind, "wrong-object");
}

TEST(CriticFailures, NoDecoyNoWrongObject) {
  // A task whose moved object has no other of its kind in the scene never gets the kind.
  for (const SuiteSpec& full : AllSuites()) {
    for (const TaskSpec& t : full.tasks) {
      if (HasDecoy(t)) continue;
      SuiteSpec one = full;
      one.tasks = {t};
      const auto made = BuildCriticFailures(one, {.per_task = 5, .image = 16, .seed = 0, .wrong_object = true}, nullptr);
      for (const auto& r : made) EXPECT_NE(r.kind, "wrong-object") << t.name;
      return;  // one such task is enough
    }
  }
  GTEST_SKIP() << "every task of every suite has a decoy";
}

TEST(CriticFailures, BadOptionsThrowWithTheValue) {
  const SuiteSpec suite = FirstTasks("object", 1);
  try {
    BuildCriticFailures(suite, {.per_task = -1}, nullptr);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(BuildCriticFailures(suite, {.per_task = 1, .seed = 4}, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace evolve
