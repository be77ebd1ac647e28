// Safety limits (issue 18 §4): clamping never changes an action within the limits, keeps a
// policy that always commands the maximum inside a workspace box, and ends a rollout that
// breaks a limit as unsafe; the defaults never bind on the scripted experts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "actor/sim/safety.h"
#include "actor/sim/scripted_expert.h"
#include "tests/actor/sim/test_env.h"

namespace evolve {
namespace {

TEST(ClampAction, AnActionWithinTheLimitsIsReturnedBitForBit) {
  const SafetyLimits limits;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 1000; ++k) {
    Action a;
    for (double& x : a) x = u(rng);
    const Action before = a;
    EXPECT_FALSE(ClampAction(limits, {0.0, 0.0, 0.2}, &a)) << k;
    for (int i = 0; i < kActionDim; ++i) EXPECT_EQ(a[i], before[i]) << k << " " << i;
  }
}

TEST(ClampAction, TheWorkspaceFacesPerStepNormsAndNonFiniteValuesAreClamped) {
  SafetyLimits limits;
  limits.workspace_lo = {-0.1, -0.1, 0.0};
  limits.workspace_hi = {0.1, 0.1, 0.3};
  limits.max_translation = 0.01;
  // 5 mm from the +x face: at most 0.25 of a full step may go that way.
  Action a = {1, 0, 0, 0, 0, 0, -1};
  EXPECT_TRUE(ClampAction(limits, {0.095, 0.0, 0.1}, &a));
  EXPECT_NEAR(a[0], 0.25, 1e-12);
  EXPECT_EQ(a[6], -1);
  // Outside the box: only back towards it.
  a = {0.3, -0.3, 0, 0, 0, 0, 1};
  EXPECT_TRUE(ClampAction(limits, {0.2, 0.0, 0.1}, &a));
  EXPECT_EQ(a[0], 0.0);
  EXPECT_EQ(a[1], -0.3);
  a = {-0.3, 0, 0, 0, 0, 0, 1};
  EXPECT_FALSE(ClampAction(limits, {0.2, 0.0, 0.1}, &a)) << "moving back in is allowed";
  // The translation norm: 0.02 * |(1, 1, 0)| = 2.8 cm scaled to 1 cm, direction kept.
  a = {1, 1, 0, 0, 0, 0, 0};
  EXPECT_TRUE(ClampAction(limits, {0.0, 0.0, 0.1}, &a));
  EXPECT_NEAR(std::hypot(a[0], a[1]) * ControlSpec::kMaxDeltaPos, 0.01, 1e-12);
  EXPECT_EQ(a[0], a[1]);
  a = {std::numeric_limits<double>::quiet_NaN(), 0, 0, 0, 0, 0, 0};
  EXPECT_TRUE(ClampAction(limits, {0.0, 0.0, 0.1}, &a));
  EXPECT_EQ(a[0], 0.0);
}

TEST(SafetyLimits, APolicyAlwaysCommandingTheMaximumStaysInsideTheBox) {
  auto env = testing::MakeEnv("object", 0);
  ASSERT_NE(env, nullptr);
  env->Reset(3000000);
  SafetyLimits limits;
  const auto start = env->GetProprio().ee_pos;
  for (int i = 0; i < 3; ++i) {
    limits.workspace_lo[i] = start[i] - 0.05;
    limits.workspace_hi[i] = start[i] + 0.05;
  }
  int clamped = 0;
  for (int step = 0; step < 120; ++step) {
    const double s = step < 60 ? 1.0 : -1.0;  // full speed one way, then the other
    Action a = {s, s, s, 0, 0, 0, -1};
    clamped += ClampAction(limits, env->GetProprio().ee_pos, &a);
    ASSERT_NE(env->Step(a), StepStatus::kUnstable);
    EXPECT_EQ(SafetyViolation(limits, *env), "") << "step " << step;
  }
  const auto end = env->GetProprio().ee_pos;
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::fabs(end[i] - start[i]), 0.05 + limits.workspace_margin) << i;
  EXPECT_GT(clamped, 50) << "the box was reached and held";
}

TEST(SafetyLimits, AStateOutsideTheWorkspaceOrAHardContactIsUnsafe) {
  auto env = testing::MakeEnv("object", 0);
  ASSERT_NE(env, nullptr);
  env->Reset(3000000);
  SafetyLimits limits;
  EXPECT_EQ(SafetyViolation(limits, *env), "");
  limits.workspace_hi[2] = env->GetProprio().ee_pos[2] - 0.1;
  const std::string why = SafetyViolation(limits, *env);
  EXPECT_NE(why.find("left the workspace: axis z"), std::string::npos) << why;
  limits = SafetyLimits();
  limits.max_contact_force = 1e-9;  // the objects resting on the table already push harder
  for (int k = 0; k < 5; ++k) env->Step({0, 0, 0, 0, 0, 0, -1});
  EXPECT_NE(SafetyViolation(limits, *env).find("a contact pushed with"), std::string::npos);
}

TEST(SafetyLimits, TheDefaultsNeverBindOnTheScriptedExperts) {
  // One task of every suite, the expert from a test-time init state to its end: no action
  // clamped and no state unsafe, so the defaults leave competent behaviour alone.
  double max_force = 0;
  for (const char* suite : {"spatial", "object", "goal", "long"}) {
    auto env = testing::MakeEnv(suite, 1);
    ASSERT_NE(env, nullptr);
    env->Reset(3000000);
    ScriptedExpert expert(*env, 1);
    const SafetyLimits& limits = env->task().limits;
    for (int step = 0; step < env->task().max_steps && !expert.done(); ++step) {
      Action a = expert.Act();
      EXPECT_FALSE(ClampAction(limits, env->GetProprio().ee_pos, &a)) << suite << " step " << step;
      if (env->Step(a) == StepStatus::kUnstable) break;
      EXPECT_EQ(SafetyViolation(limits, *env), "") << suite << " step " << step;
      for (int c = 0; c < env->data()->ncon; ++c) {
        mjtNum f[6];
        mj_contactForce(env->model(), env->data(), c, f);
        max_force = std::max(max_force, f[0]);
      }
    }
  }
  RecordProperty("max_contact_force_N", std::to_string(max_force));
  std::printf("largest contact normal force over the experts: %.1f N (limit %.0f N)\n", max_force,
              SafetyLimits().max_contact_force);
}

}  // namespace
}  // namespace evolve
