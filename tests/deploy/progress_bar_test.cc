// ProgressBar as a log file sees it (stderr not a terminal: a plain line at every 10%).

#include "deploy/cli/progress_bar.h"

#include <gtest/gtest.h>

#include <string>

namespace evolve {
namespace {

TEST(ProgressBar, LinesAtEveryTenthOfTheWork) {
  testing::internal::CaptureStderr();
  {
    ProgressBar bar("job", 4);
    bar.Add(1, "first");
    bar.Add(3);
  }
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("job [..............................] 0/4 0.0/s eta 0s \n"), std::string::npos) << err;
  EXPECT_NE(err.find("job [#######.......................] 1/4 "), std::string::npos) << err;
  EXPECT_NE(err.find("] 4/4 "), std::string::npos) << err;
  EXPECT_NE(err.find("first"), std::string::npos) << "the note stays until another is given: " << err;
}

// A resumed job (here half done before) starts its bar half full, and its rate counts only
// the work of this attempt: nothing yet, so no rate and no eta, where counting the work done
// before would give a rate of thousands per second in the first millisecond.
TEST(ProgressBar, WorkDoneBeforeFillsTheBarButNotTheRate) {
  testing::internal::CaptureStderr();
  { ProgressBar bar("ttt long", 128, 64); }
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("ttt long [###############...............] 64/128 0.0/s eta 0s"), std::string::npos) << err;
  testing::internal::CaptureStderr();
  { ProgressBar bar("clamped", 4, 9); }
  EXPECT_NE(testing::internal::GetCapturedStderr().find("4/4"), std::string::npos);
}

}  // namespace
}  // namespace evolve
