// LCM URL resolution and run-scoped channels, with real traffic over memq:// showing that
// two runs on one LCM do not see each other's messages.
#include "lcmtypes/lcm_names.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <lcm/lcm-cpp.hpp>

#include "evolve/stage_t.hpp"

namespace evolve {
namespace {

TEST(LcmNames, UrlComesFromTheFlagThenTheEnvironment) {
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7700?ttl=1", 1);
  EXPECT_EQ(ResolveLcmUrl("memq://"), "memq://");
  EXPECT_EQ(ResolveLcmUrl(""), "udpm://239.255.76.67:7700?ttl=1");
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(ResolveLcmUrl(""), "");
}

TEST(LcmNames, ChannelsAreScopedByRun) {
  EXPECT_EQ(RunChannel("run_7", "JOB"), "EVOLVE_RUN_7_JOB");
  EXPECT_THROW(RunChannel("bad id", "JOB"), std::invalid_argument);
  EXPECT_THROW(RunChannel("", "JOB"), std::invalid_argument);
  EXPECT_THROW(RunChannel(std::string(33, 'a'), "JOB"), std::invalid_argument);
  EXPECT_THROW(RunChannel(std::string(32, 'a'), std::string(30, 'N')), std::invalid_argument);
}

struct Counter {
  int seen = 0;
  std::string run;
  void On(const lcm::ReceiveBuffer*, const std::string&, const stage_t* msg) {
    ++seen;
    run = msg->run_id;
  }
};

TEST(LcmNames, TwoRunsOnOneLcmDoNotSeeEachOther) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  Counter a, b;
  lcm.subscribe(RunChannel("alpha", "STAGE"), &Counter::On, &a);
  lcm.subscribe(RunChannel("beta", "STAGE"), &Counter::On, &b);
  stage_t m{};
  m.run_id = "alpha";
  for (int i = 0; i < 3; ++i) lcm.publish(RunChannel("alpha", "STAGE"), &m);
  m.run_id = "beta";
  lcm.publish(RunChannel("beta", "STAGE"), &m);
  while (lcm.handleTimeout(10) > 0) {
  }
  EXPECT_EQ(a.seen, 3);
  EXPECT_EQ(a.run, "alpha");
  EXPECT_EQ(b.seen, 1);
  EXPECT_EQ(b.run, "beta");
}

}  // namespace
}  // namespace evolve
