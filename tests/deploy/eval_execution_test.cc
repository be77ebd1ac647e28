#include "deploy/evolve/eval_execution.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace evolve::cli {
namespace {

// What evolve sft records, and the metadata test-time training writes (no record): evolve
// eval --ensemble auto follows the record and runs whole chunks without one.
TEST(EvalExecution, AutoFollowsTheRecordedChoiceAndRunsWholeChunksWithoutOne) {
  EXPECT_EQ(AutoExecution(R"({"kind":"policy","data":["d.hdf5"],"steps":2000,"execution":{"ensemble_decay":0.5,)"
                              R"("states":"validation","trials_per_task":10}})").decay,
            0.5);
  EXPECT_EQ(AutoExecution(R"({"kind":"policy","execution":{"ensemble_decay":0}})").decay, 0.0);
  EXPECT_EQ(AutoExecution(R"({"kind":"policy","execution":{"ensemble_decay":null}})").decay, std::nullopt);
  EXPECT_EQ(AutoExecution(R"({"kind":"policy","data":["d.hdf5"],"steps":2000,"weight_version":0})").decay, std::nullopt)
      << "an SFT checkpoint from before the choice";
  EXPECT_EQ(AutoExecution(R"({"kind":"policy","run_id":"r1","weight_version":12,"learner_state":{}})").decay, std::nullopt);
  EXPECT_EQ(AutoExecution(R"({"kind":"policy","ttt_iteration":3,"weight_version":30})").decay, std::nullopt);
  for (const std::string m : {"{}", "", "not json", "[1, 2]", R"({"execution":"fast"})", R"({"execution":{}})",
                              R"({"execution":{"ensemble_decay":"1"}})"})
    EXPECT_EQ(AutoExecution(m).decay, std::nullopt) << m;
}

TEST(EvalExecution, TheBestRateWinsAndATieGoesToTheCheaperMode) {
  ASSERT_EQ(ExecutionCandidates().size(), 5u);
  EXPECT_EQ(ExecutionCandidates()[0], (Execution{std::nullopt, 8})) << "whole chunks first: the cheapest";
  EXPECT_EQ(ExecutionCandidates()[4], (Execution{std::nullopt, 4})) << "half chunks last: ties among the first four as before";
  EXPECT_EQ(ChooseExecution({0.78, 0.85, 0.83, 0.84, 0.8}), 1u);
  EXPECT_EQ(ChooseExecution({0.89, 0.84, 0.88, 0.81, 0.89}), 0u);
  EXPECT_EQ(ChooseExecution({0.5, 0.6, 0.6, 0.6, 0.61}), 4u);
  EXPECT_EQ(ChooseExecution({0, 0, 0, 0, 0}), 0u);
  EXPECT_THROW(ChooseExecution({0.5, 0.6}), std::invalid_argument);
  EXPECT_THROW(ChooseExecution({0.5, 0.6, 0.6, 0.6}), std::invalid_argument) << "the four candidates of before";
  EXPECT_EQ(ExecutionWord({std::nullopt, 8}), "off");
  EXPECT_EQ(ExecutionWord({0.5, 1}), "0.5");
  EXPECT_EQ(ExecutionWord({0.0, 1}), "0");
  EXPECT_EQ(ExecutionWord({1.0, 1}), "1");
  EXPECT_EQ(ExecutionWord({std::nullopt, 4}), "off/4");
  EXPECT_EQ(ExecutionWord({0.5, 2}), "0.5/2");
  EXPECT_EQ(ExecutionText({std::nullopt, 8}), "whole chunks");
  EXPECT_EQ(ExecutionText({std::nullopt, 4}), "whole chunks, 4 of 8 steps");
  EXPECT_EQ(ExecutionText({0.5, 1}), "D = 0.5");
  EXPECT_EQ(ExecutionText({0.5, 2}), "D = 0.5, every 2 steps");
  EXPECT_EQ(EnsembleWord(std::nullopt), "off");
  EXPECT_EQ(EnsembleWord(1.0), "1");
}

// A task runs its own best only where it beats the suite's choice on it by more than the
// margin; a task the record does not name, or a record without "tasks", runs as the suite's
// choice.
TEST(EvalExecution, EachTaskRunsAsItsOwnChoiceAndTheOthersAsTheSuites) {
  // Candidates off, D 0, 0.5, 1, off/4 (rows) on four tasks (columns); the suite's choice is D 1.
  const std::vector<std::vector<double>> rates = {
      {0.9, 0.2, 0.5, 0.8}, {0.5, 0.9, 0.5, 0.1}, {0.5, 0.9, 0.9, 0.1}, {0.2, 0.7, 0.6, 0.75}, {0.9, 0.1, 0.2, 0.3}};
  EXPECT_EQ(ChooseExecutionPerTask(rates, 3, 0.0), (std::vector<size_t>{0, 1, 2, 0}))
      << "margin 0: each task's best, a tie to the earlier (task 1: D 0)";
  EXPECT_EQ(ChooseExecutionPerTask(rates, 3, 0.2), (std::vector<size_t>{0, 3, 2, 3}))
      << "0.2: task 0 (+0.7 over D 1) and task 2 (+0.3) switch; task 1 (+0.2, rounding aside) and task 3 (+0.05) do not";
  EXPECT_EQ(ChooseExecutionPerTask(rates, 3, 1.0), (std::vector<size_t>{3, 3, 3, 3}));
  EXPECT_EQ(ChooseExecutionPerTask({{}, {}, {}, {}, {}}, 0, 0.2), std::vector<size_t>{});
  EXPECT_THROW(ChooseExecutionPerTask({{0.5}, {0.5}}, 0, 0.2), std::invalid_argument);
  EXPECT_THROW(ChooseExecutionPerTask({{0.5, 0.5}, {0.5}, {0.5}, {0.5}, {0.5}}, 0, 0.2), std::invalid_argument);
  EXPECT_THROW(ChooseExecutionPerTask(rates, 5, 0.2), std::invalid_argument);
  EXPECT_THROW(ChooseExecutionPerTask(rates, 0, -0.1), std::invalid_argument);

  const std::string record = R"({"kind":"policy","execution":{"ensemble_decay":1,"states":"validation",)"
                             R"("trials_per_task":10,"tasks":{"long_4_mugs_on_plates":{"ensemble_decay":null},)"
                             R"("long_6_mug":{"ensemble_decay":0.5}}}})";
  EXPECT_EQ(AutoExecution(record, "long_4_mugs_on_plates").decay, std::nullopt);
  EXPECT_EQ(AutoExecution(record, "long_6_mug").decay, 0.5);
  EXPECT_EQ(AutoExecution(record, "long_0_soup").decay, 1.0) << "not named: the suite's choice";
  EXPECT_EQ(AutoExecution(record).decay, 1.0);
  EXPECT_EQ(AutoExecution(R"({"execution":{"ensemble_decay":0.5}})", "long_6_mug").decay, 0.5);
  EXPECT_EQ(AutoExecution(R"({"execution":{"ensemble_decay":0.5,"tasks":[1]}})", "long_6_mug").decay, 0.5);
  EXPECT_EQ(AutoExecution(R"({"kind":"policy","ttt_iteration":3})", "long_6_mug").decay, std::nullopt);
  EXPECT_EQ(AutoExecution(record, "long_6_mug"), (Execution{0.5, 1})) << "no execute_steps: the default, every step";
  EXPECT_EQ(AutoExecution(record, "long_4_mugs_on_plates"), (Execution{std::nullopt, 8}));
  EXPECT_EQ(ChooseExecutionPerTask({{0.5}, {0.5}, {0.5}, {0.6}, {0.7}}, 3, 0.0), std::vector<size_t>{4}) << "half chunks win";

  // Half chunks as evolve sft records them, and what evolve eval makes of odd steps.
  const std::string halves = R"({"execution":{"ensemble_decay":null,"execute_steps":4,"tasks":{)"
                             R"("long_4_mugs_on_plates":{"ensemble_decay":null,"execute_steps":4},)"
                             R"("long_6_mug":{"ensemble_decay":1,"execute_steps":1},)"
                             R"("long_8_pots":{"ensemble_decay":null,"execute_steps":8}}}})";
  EXPECT_EQ(AutoExecution(halves, "long_4_mugs_on_plates"), (Execution{std::nullopt, 4}));
  EXPECT_EQ(AutoExecution(halves, "long_6_mug"), (Execution{1.0, 1}));
  EXPECT_EQ(AutoExecution(halves, "long_8_pots"), (Execution{std::nullopt, 8}));
  EXPECT_EQ(AutoExecution(halves, "long_0_soup"), (Execution{std::nullopt, 4})) << "not named: the suite's choice";
  for (const std::string k : {"0", "9", "4.5", "\"4\"", "null"})
    EXPECT_EQ(AutoExecution(R"({"execution":{"ensemble_decay":null,"execute_steps":)" + k + "}}"), (Execution{std::nullopt, 8}))
        << "execute_steps " << k << " is none of 1..8: the default";
  EXPECT_TRUE(HasExecutionRecord(record));
  EXPECT_TRUE(HasExecutionRecord(R"({"execution":{"ensemble_decay":null}})")) << "whole chunks chosen is a choice";
  EXPECT_FALSE(HasExecutionRecord(R"({"kind":"policy","ttt_iteration":3})"));
  EXPECT_FALSE(HasExecutionRecord("not json"));
}

}  // namespace
}  // namespace evolve::cli
