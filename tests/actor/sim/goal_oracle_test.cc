// Each predicate is true and false on states built for it.
#include <gtest/gtest.h>

#include "actor/sim/goal_oracle.h"
#include "actor/sim/suites.h"
#include "tests/actor/sim/test_env.h"

namespace evolve {
namespace {

using testing::MakeEnv;

TEST(GoalOracle, OnHoldsOnlyWhenRestingOnTheSurface) {
  auto env = MakeEnv("spatial", 0);  // bowl_target on plate_top
  const Predicate on = env->task().goal[0];
  ASSERT_EQ(on.kind, PredicateKind::kOn);
  EXPECT_FALSE(PredicateHolds(on, *env)) << "init state must not already succeed";
  const auto plate = env->SitePos("plate_top");
  const double h = env->ObjectHalf("bowl_target")[2];
  env->SetObjectPosition("bowl_target", {plate[0], plate[1], plate[2] + h});
  EXPECT_TRUE(PredicateHolds(on, *env));
  EXPECT_TRUE(TaskSucceeded(*env));
  env->SetObjectPosition("bowl_target", {plate[0], plate[1], plate[2] + h + 0.1});  // held above
  EXPECT_FALSE(PredicateHolds(on, *env));
  env->SetObjectPosition("bowl_target", {plate[0] + 0.12, plate[1], h});  // beside it
  EXPECT_FALSE(PredicateHolds(on, *env));
}

TEST(GoalOracle, InHoldsInsideTheContainerOnly) {
  auto env = MakeEnv("object", 0);  // alphabet soup in the basket
  const Predicate in = env->task().goal[0];
  ASSERT_EQ(in.kind, PredicateKind::kIn);
  EXPECT_FALSE(PredicateHolds(in, *env));
  const auto s = env->SitePos("basket_inside"), sh = env->SiteHalf("basket_inside");
  const double h = env->ObjectHalf(in.a)[2];
  env->SetObjectPosition(in.a, {s[0], s[1], s[2] - sh[2] + h});
  EXPECT_TRUE(PredicateHolds(in, *env));
  env->SetObjectPosition(in.a, {s[0], s[1], s[2] + sh[2] + 0.05 + h});  // above the rim
  EXPECT_FALSE(PredicateHolds(in, *env));
  env->SetObjectPosition(in.a, {s[0] + sh[0] + 0.05, s[1], h});  // beside the basket
  EXPECT_FALSE(PredicateHolds(in, *env));
}

TEST(GoalOracle, OpenAndClosedFollowTheDrawerJoint) {
  auto env = MakeEnv("goal", 0);
  const Predicate open{PredicateKind::kOpen, "cabinet_bottom_drawer", ""};
  const Predicate closed{PredicateKind::kClosed, "cabinet_bottom_drawer", ""};
  EXPECT_FALSE(PredicateHolds(open, *env));
  EXPECT_TRUE(PredicateHolds(closed, *env));
  env->SetJointPos("cabinet_bottom_drawer", kDrawerTravel);
  EXPECT_TRUE(PredicateHolds(open, *env));
  EXPECT_FALSE(PredicateHolds(closed, *env));
  env->SetJointPos("cabinet_bottom_drawer", 0.05);  // ajar: neither
  EXPECT_FALSE(PredicateHolds(open, *env));
  EXPECT_FALSE(PredicateHolds(closed, *env));
}

TEST(GoalOracle, TurnedOnFollowsTheSwitch) {
  auto env = MakeEnv("goal", 7);
  const Predicate on = env->task().goal[0];
  ASSERT_EQ(on.kind, PredicateKind::kTurnedOn);
  EXPECT_FALSE(PredicateHolds(on, *env));
  env->SetJointPos("stove_switch", kStoveOnAngle + 0.1);
  EXPECT_TRUE(PredicateHolds(on, *env));
  env->SetJointPos("stove_switch", kStoveOnAngle - 0.1);
  EXPECT_FALSE(PredicateHolds(on, *env));
}

TEST(GoalOracle, InRegionIsTheRectangleBesideTheReference) {
  auto env = MakeEnv("goal", 5);  // plate in front of the stove
  const Predicate region = env->task().goal[0];
  ASSERT_EQ(region.kind, PredicateKind::kInRegion);
  EXPECT_FALSE(PredicateHolds(region, *env));
  const auto stove = env->BodyPos("stove");
  const double h = env->ObjectHalf("plate")[2];
  env->SetObjectPosition("plate", {stove[0] + region.offset[0], stove[1] + region.offset[1], h});
  EXPECT_TRUE(PredicateHolds(region, *env));
  env->SetObjectPosition("plate", {stove[0] + region.offset[0] + region.half[0] + 0.02, stove[1] + region.offset[1], h});
  EXPECT_FALSE(PredicateHolds(region, *env));
}

TEST(GoalOracle, ConjunctionNeedsEverySubGoal) {
  auto env = MakeEnv("long", 3);  // bowl in the bottom drawer, and the drawer closed
  ASSERT_EQ(env->task().goal.size(), 2u);
  const auto s = env->SitePos("cabinet_bottom_drawer_inside"), sh = env->SiteHalf("cabinet_bottom_drawer_inside");
  env->SetObjectPosition("bowl", {s[0], s[1], s[2] - sh[2] + env->ObjectHalf("bowl")[2]});
  EXPECT_TRUE(PredicateHolds(env->task().goal[0], *env));
  EXPECT_FALSE(TaskSucceeded(*env)) << "the drawer is still open";
}

}  // namespace
}  // namespace evolve
