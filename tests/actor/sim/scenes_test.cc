// Every benchmark scene compiles with no MuJoCo warning and has what the rest relies on.
#include <gtest/gtest.h>

#include <set>

#include "actor/sim/mjcf_builder.h"
#include "actor/sim/sim_env.h"
#include "actor/sim/suites.h"

namespace evolve {
namespace {

TEST(Suites, FourSuitesOfTenTasksWithLiberoMaxSteps) {
  const auto& suites = AllSuites();
  ASSERT_EQ(suites.size(), 4u);
  const std::pair<const char*, int> expected[] = {{"spatial", 220}, {"object", 280}, {"goal", 300}, {"long", 520}};
  std::set<std::string> names, instructions;
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(suites[i].name, expected[i].first);
    ASSERT_EQ(suites[i].tasks.size(), 10u);
    for (const auto& t : suites[i].tasks) {
      EXPECT_EQ(t.max_steps, expected[i].second);
      EXPECT_FALSE(t.goal.empty()) << t.name;
      EXPECT_FALSE(t.plan.empty()) << t.name;
      names.insert(t.name);
      instructions.insert(t.instruction);
    }
  }
  EXPECT_EQ(names.size(), 40u);
  EXPECT_EQ(instructions.size(), 40u) << "every task has its own instruction";
}

TEST(Suites, FindRejectsUnknownNamesWithTheAcceptedOnes) {
  EXPECT_EQ(FindSuite("long").name, "long");
  try {
    FindSuite("libero_90");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("spatial, object, goal, long"), std::string::npos);
  }
  EXPECT_THROW(FindTask("goal", 10), std::invalid_argument);
  EXPECT_THROW(FindTask("goal", -1), std::invalid_argument);
}

TEST(Scenes, All40CompileWithoutWarningsAndExposeTheirSites) {
  for (const auto& suite : AllSuites()) {
    for (const auto& task : suite.tasks) {
      std::string error;
      auto env = SimEnv::Create(task, &error);
      ASSERT_NE(env, nullptr) << task.name << ": " << error;
      EXPECT_FALSE(env->unstable()) << task.name;
      EXPECT_EQ(env->substeps() * env->model()->opt.timestep, 0.05) << "20 Hz control";
      for (const char* cam : {"agentview", "eye_in_hand"})
        EXPECT_GE(mj_name2id(env->model(), mjOBJ_CAMERA, cam), 0) << task.name << " lacks camera " << cam;
      for (const auto& p : task.goal) {
        if (p.kind == PredicateKind::kOn || p.kind == PredicateKind::kIn) {
          EXPECT_TRUE(env->HasSite(p.b)) << task.name << " goal names missing site " << p.b;
        }
      }
    }
  }
}

TEST(Scenes, LoaderReturnsAnErrorTextInsteadOfCrashing) {
  std::string error;
  EXPECT_EQ(LoadMjcfString("<mujoco><worldbody><geom type='box'/></worldbody>", &error), nullptr);
  EXPECT_NE(error.find("did not compile"), std::string::npos) << error;
  error.clear();
  EXPECT_EQ(LoadMjcfString("<mujoco><worldbody><body><geom type='sphere' size='0.1' mass='-1'/></body></worldbody></mujoco>", &error), nullptr);
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace evolve
