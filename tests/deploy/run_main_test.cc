#include "deploy/cli/run_main.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "deploy/cli/flag_parser.h"

namespace evolve {
namespace {

TEST(RunMain, TheBodysStatusIsTheExitStatus) {
  EXPECT_EQ(RunMain("prog", [] { return 0; }), 0);
  EXPECT_EQ(RunMain("prog", [] { return 3; }), 3);
}

TEST(RunMain, AUsageErrorExitsTwoWithItsOwnText) {
  testing::internal::CaptureStderr();
  const int rc = RunMain("evolve-x", []() -> int { throw UsageError("evolve-x: --n: expected an integer, got 'q'"); });
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 2);
  EXPECT_EQ(err, "evolve-x: --n: expected an integer, got 'q'\n");
}

TEST(RunMain, AnyOtherErrorExitsOneNamingTheProgram) {
  testing::internal::CaptureStderr();
  const int rc = RunMain("evolve-x", []() -> int { throw std::runtime_error("LCM did not start"); });
  EXPECT_EQ(rc, 1);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "evolve-x: error: LCM did not start\n");
  testing::internal::CaptureStderr();
  EXPECT_EQ(RunMain("evolve-x", []() -> int { throw 42; }), 1);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "evolve-x: error: an exception of unknown type\n");
}

}  // namespace
}  // namespace evolve
