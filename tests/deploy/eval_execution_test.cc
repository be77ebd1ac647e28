#include "deploy/evolve/eval_execution.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace evolve::cli {
namespace {

// What evolve sft records, and the metadata test-time training writes (no record): evolve
// eval --ensemble auto follows the record and runs whole chunks without one.
TEST(EvalExecution, AutoFollowsTheRecordedChoiceAndRunsWholeChunksWithoutOne) {
  EXPECT_EQ(AutoEnsembleDecay(R"({"kind":"policy","data":["d.hdf5"],"steps":2000,"execution":{"ensemble_decay":0.5,)"
                              R"("states":"validation","trials_per_task":10}})"),
            0.5);
  EXPECT_EQ(AutoEnsembleDecay(R"({"kind":"policy","execution":{"ensemble_decay":0}})"), 0.0);
  EXPECT_EQ(AutoEnsembleDecay(R"({"kind":"policy","execution":{"ensemble_decay":null}})"), std::nullopt);
  EXPECT_EQ(AutoEnsembleDecay(R"({"kind":"policy","data":["d.hdf5"],"steps":2000,"weight_version":0})"), std::nullopt)
      << "an SFT checkpoint from before the choice";
  EXPECT_EQ(AutoEnsembleDecay(R"({"kind":"policy","run_id":"r1","weight_version":12,"learner_state":{}})"), std::nullopt);
  EXPECT_EQ(AutoEnsembleDecay(R"({"kind":"policy","ttt_iteration":3,"weight_version":30})"), std::nullopt);
  for (const std::string m : {"{}", "", "not json", "[1, 2]", R"({"execution":"fast"})", R"({"execution":{}})",
                              R"({"execution":{"ensemble_decay":"1"}})"})
    EXPECT_EQ(AutoEnsembleDecay(m), std::nullopt) << m;
}

TEST(EvalExecution, TheBestRateWinsAndATieGoesToTheCheaperMode) {
  ASSERT_EQ(ExecutionCandidates().size(), 4u);
  EXPECT_EQ(ExecutionCandidates()[0], std::nullopt) << "whole chunks first: the cheapest";
  EXPECT_EQ(ChooseExecution({0.78, 0.85, 0.83, 0.84}), 1u);
  EXPECT_EQ(ChooseExecution({0.89, 0.84, 0.88, 0.81}), 0u);
  EXPECT_EQ(ChooseExecution({0.5, 0.6, 0.6, 0.6}), 1u);
  EXPECT_EQ(ChooseExecution({0, 0, 0, 0}), 0u);
  EXPECT_THROW(ChooseExecution({0.5, 0.6}), std::invalid_argument);
  EXPECT_EQ(ExecutionWord(std::nullopt), "off");
  EXPECT_EQ(ExecutionWord(0.5), "0.5");
  EXPECT_EQ(ExecutionWord(0.0), "0");
  EXPECT_EQ(ExecutionWord(1.0), "1");
}

}  // namespace
}  // namespace evolve::cli
