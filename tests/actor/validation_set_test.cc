// The critic's validation set with the weak policy's own successes: a success of the
// policy is kept as kind "policy" with the expert's 32-step hold, a task whose policy
// does not succeed has its share made up by the expert, and bad options are refused with
// their values.
#include "actor/validation_set.h"

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>

#include "actor/sim/suites.h"

namespace evolve {
namespace {

class ValidationSetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    policy.Init(&p, 3);
    o.successes = 1;
    o.failures = 0;
    o.image = 16;
    o.policy = &policy;
    o.policy_params = p.data();
  }
  // One task of a suite.
  static SuiteSpec OneTask(const std::string& name, int task) {
    SuiteSpec s = FindSuite(name);
    s.tasks = {s.tasks[task]};
    return s;
  }
  VlaPolicy policy{VlaPolicy::Config{64, 16}};
  nn::Vec p;
  ValidationOptions o;
};

TEST_F(ValidationSetTest, APolicySuccessIsKeptWithTheHold) {
  // goal's task 0 with its goal turned into one that holds from the start (the bottom
  // drawer closed): the untrained policy succeeds at its first chunk.
  SuiteSpec suite = OneTask("goal", 0);
  suite.tasks[0].goal = {{PredicateKind::kClosed, "cabinet_bottom_drawer", ""}};
  o.policy_successes = 1;
  o.policy_success_tries = 1;
  const auto set = BuildValidationSet(suite, o, nullptr);
  ASSERT_EQ(set.size(), 1u);
  EXPECT_EQ(set[0].kind, "policy");
  EXPECT_TRUE(set[0].success);
  EXPECT_EQ(set[0].final_progress, 1.0);
  // The first frame, at least one policy step, and the 32 steps of the hold.
  EXPECT_GE(set[0].steps(), 33);
  EXPECT_LE(set[0].steps(), 32 + 8) << "the rollout stops at the success (one chunk at most)";
  EXPECT_EQ(set[0].agentview[0].size(), 16u * 16 * 3);
}

TEST_F(ValidationSetTest, AShortfallIsMadeUpByTheExpert) {
  // The untrained policy does not finish object's task 0 in its one try: the expert does.
  const SuiteSpec suite = OneTask("object", 0);
  o.successes = 2;
  o.policy_successes = 1;
  o.policy_success_tries = 1;
  const auto set = BuildValidationSet(suite, o, nullptr);
  ASSERT_EQ(set.size(), 2u);
  for (const auto& r : set) {
    EXPECT_TRUE(r.success);
    EXPECT_EQ(r.kind, "expert");
  }
}

TEST_F(ValidationSetTest, NoPolicySuccessesAskedLeavesTheSetAsItWas) {
  // policy_successes 0 touches neither the init-state stream nor the kinds.
  const SuiteSpec suite = OneTask("object", 0);
  o.successes = 1;
  o.failures = 1;
  const auto a = BuildValidationSet(suite, o, nullptr);
  o.policy_success_tries = 5;  // read only when successes of the policy are asked for
  const auto b = BuildValidationSet(suite, o, nullptr);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].kind, b[i].kind);
    EXPECT_EQ(a[i].agentview, b[i].agentview);
  }
  EXPECT_EQ(a[0].kind, "expert");
}

TEST_F(ValidationSetTest, TheWrongObjectIsAFailureKindWhereTheSceneHasADecoy) {
  // spatial task 0 without a policy: drop, wrong target, stall, then the wrong object (the
  // other black bowl carried to the plate), which the oracle calls a failure.
  const SuiteSpec suite = OneTask("spatial", 0);
  o.policy = nullptr;
  o.policy_params = nullptr;
  o.successes = 0;
  o.failures = 4;
  o.wrong_object = true;
  const auto set = BuildValidationSet(suite, o, nullptr);
  std::map<std::string, int> kinds;
  for (const auto& r : set) {
    ++kinds[r.kind];
    EXPECT_FALSE(r.success) << r.kind;
  }
  EXPECT_EQ(kinds["wrong-object"], 1);
  // Off, the published three kinds only.
  o.wrong_object = false;
  for (const auto& r : BuildValidationSet(suite, o, nullptr)) EXPECT_NE(r.kind, "wrong-object");
}

TEST_F(ValidationSetTest, BadOptionsThrowWithTheValue) {
  const SuiteSpec suite = OneTask("object", 0);
  auto message = [&](ValidationOptions bad) {
    try {
      BuildValidationSet(suite, bad, nullptr);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  ValidationOptions bad = o;
  bad.policy_successes = 2;  // more than the 1 success of the set
  EXPECT_NE(message(bad).find("got 2"), std::string::npos) << message(bad);
  bad.policy_successes = -1;
  EXPECT_NE(message(bad).find("got -1"), std::string::npos) << message(bad);
  bad = o;
  bad.policy_successes = 1;
  bad.policy = nullptr;
  bad.policy_params = nullptr;
  EXPECT_NE(message(bad).find("without a policy"), std::string::npos) << message(bad);
  bad = o;
  bad.policy_success_tries = 0;
  EXPECT_NE(message(bad).find("got 0"), std::string::npos) << message(bad);
}

}  // namespace
}  // namespace evolve
