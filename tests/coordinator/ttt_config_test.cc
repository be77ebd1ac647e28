// The run configuration: defaults round-trip through --print-config's JSON, and a file
// with an unknown key, a wrong type or an out-of-range value is refused with the file,
// the key and what is accepted.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "coordinator/ttt_config.h"

namespace evolve {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    TttConfig::FromJson(text, "run.json", TttConfig());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TttConfig, DefaultsRoundTripThroughTheirJson) {
  const TttConfig d;
  const TttConfig back = TttConfig::FromJson(d.ToJson(), "defaults", TttConfig());
  EXPECT_EQ(back.ToJson(), d.ToJson());
  EXPECT_EQ(back.group, 8);
  EXPECT_EQ(back.reward, "interval");
}

TEST(TttConfig, ValuesOverrideTheDefaults) {
  const TttConfig c = TttConfig::FromJson(
      R"({"suite": "long", "tasks": [1, 3], "iterations": 5, "lr": 0.0001, "horizon_fractions": [0.5, 1.0],
          "horizon_stages": false, "reward": "uniform-4", "lr_warmup_steps": 40})",
      "x", TttConfig());
  EXPECT_EQ(c.suite, "long");
  EXPECT_EQ(c.tasks, (std::vector<int>{1, 3}));
  EXPECT_EQ(c.iterations, 5);
  EXPECT_FLOAT_EQ(c.lr, 1e-4f);
  EXPECT_EQ(c.horizon.fractions, (std::vector<double>{0.5, 1.0}));
  EXPECT_FALSE(c.horizon.enabled);
  EXPECT_EQ(c.reward, "uniform-4");
  EXPECT_EQ(c.lr_warmup_steps, 40);
  EXPECT_EQ(TttConfig().lr_warmup_steps, 0);  // none: what the published figures used
}

TEST(TttConfig, UnknownKeysWrongTypesAndRangesAreRefusedWithFileKeyAndAccepted) {
  std::string e = ErrorOf(R"({"itertions": 3})");
  EXPECT_NE(e.find("run.json"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'itertions'"), std::string::npos) << e;
  EXPECT_NE(e.find("iterations"), std::string::npos) << e;  // the accepted keys are listed
  e = ErrorOf(R"({"group": "eight"})");
  EXPECT_NE(e.find("'group'"), std::string::npos) << e;
  EXPECT_NE(e.find("wrong type"), std::string::npos) << e;
  EXPECT_NE(e.find("[2, 64]"), std::string::npos) << e;
  e = ErrorOf(R"({"group": 1})");
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  e = ErrorOf(R"({"iterations": 2.5})");
  EXPECT_NE(e.find("'iterations'"), std::string::npos) << e;
  e = ErrorOf(R"({"suite": "kitchen"})");
  EXPECT_NE(e.find("'suite'"), std::string::npos) << e;
  e = ErrorOf(R"({"reward": "magic"})");
  EXPECT_NE(e.find("'reward'"), std::string::npos) << e;
  e = ErrorOf(R"({"horizon_fractions": [0.7, 0.4, 1.0]})");
  EXPECT_NE(e.find("'horizon_fractions'"), std::string::npos) << e;
  e = ErrorOf(R"({"tasks": [11]})");
  EXPECT_NE(e.find("'tasks'"), std::string::npos) << e;
  e = ErrorOf(R"({"retransmit_first_s": 2, "retransmit_max_s": 1})");
  EXPECT_NE(e.find("retransmit_max_s"), std::string::npos) << e;
  e = ErrorOf(R"({"synchronous": false, "groups_per_step": 0})");
  EXPECT_NE(e.find("groups_per_step 0 needs a synchronous run"), std::string::npos) << e;
  e = ErrorOf(R"({"deadman_s": 0.5})");  // below 4 status periods of 0.25 s: it would fire in a healthy run
  EXPECT_NE(e.find("deadman_s must be 0 (off) or at least 4 status periods (1 s"), std::string::npos) << e;
  EXPECT_NE(e.find("got 0.5"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(R"({"deadman_s": 0})"), "");
  EXPECT_EQ(ErrorOf(R"({"deadman_s": 1})"), "");
  e = ErrorOf(R"({"kl_beta": 11})");
  EXPECT_NE(e.find("'kl_beta'"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(R"({"kl_beta": 0.05})"), "");
  e = ErrorOf(R"({"freeze_encoder": 1})");
  EXPECT_NE(e.find("'freeze_encoder'"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(R"({"freeze_encoder": true})"), "");
  e = ErrorOf(R"({"advantage_positive_only": "yes"})");
  EXPECT_NE(e.find("'advantage_positive_only'"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(R"({"advantage_positive_only": true})"), "");
  e = ErrorOf(R"({"greedy_members": 8})");  // the default group is 8: none would sample
  EXPECT_NE(e.find("greedy_members must be less than group"), std::string::npos) << e;
  EXPECT_NE(e.find("got 8 with group 8"), std::string::npos) << e;
  e = ErrorOf(R"({"greedy_members": -1})");
  EXPECT_NE(e.find("'greedy_members'"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(R"({"greedy_members": 1})"), "");
  EXPECT_EQ(ErrorOf(R"({"greedy_members": 3, "group": 4})"), "");
  e = ErrorOf(R"({"sample_window": 256})");
  EXPECT_NE(e.find("'sample_window'"), std::string::npos) << e;
  EXPECT_NE(ErrorOf(R"({"sample_window": -1})"), "");
  EXPECT_EQ(ErrorOf(R"({"sample_window": 3})"), "");
  e = ErrorOf(R"({"gradient_surgery": true})");
  EXPECT_NE(e.find("gradient_surgery projects the groups of one step"), std::string::npos) << e;
  EXPECT_NE(e.find("got 1"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(R"({"gradient_surgery": true, "groups_per_step": 0})"), "");
  EXPECT_EQ(ErrorOf(R"({"gradient_surgery": true, "groups_per_step": 2})"), "");
  e = ErrorOf(R"({"checkpoint_every": 4, "synchronous": false})");
  EXPECT_NE(e.find("checkpoint_every 4 keeps the weights at iteration boundaries"), std::string::npos) << e;
  EXPECT_NE(ErrorOf(R"({"checkpoint_every": -1})").find("'checkpoint_every'"), std::string::npos);
  EXPECT_EQ(ErrorOf(R"({"checkpoint_every": 16})"), "");
  e = ErrorOf(R"({"update_threads": 0})");
  EXPECT_NE(e.find("'update_threads'"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(R"({"update_threads": 2})"), "");
  e = ErrorOf(R"({"envs_per_actor": 0})");
  EXPECT_NE(e.find("'envs_per_actor'"), std::string::npos) << e;
  EXPECT_NE(e.find("[1, 16]"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(R"({"envs_per_actor": 4})"), "");
  e = ErrorOf(R"({"critic_image": 96})");  // does not divide the 128 px camera frames
  EXPECT_NE(e.find("critic_image must be 0 (the policy's input size) or divide the 128 px camera frames"), std::string::npos) << e;
  EXPECT_NE(e.find("got 96"), std::string::npos) << e;
  EXPECT_NE(ErrorOf(R"({"critic_image": 256})").find("'critic_image'"), std::string::npos);
  EXPECT_EQ(ErrorOf(R"({"critic_image": 128})"), "");
  e = ErrorOf(R"({"peak_truncate": true})");  // nothing rewards a peak without reward_peak
  EXPECT_NE(e.find("set \"reward_peak\": true with it"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(R"({"peak_truncate": true, "reward_peak": true})"), "");
  e = ErrorOf(R"({"demo_loss": 0.5})");  // an anchor needs demonstrations to clone
  EXPECT_NE(e.find("set \"demo_data\" to their HDF5 file"), std::string::npos) << e;
  EXPECT_NE(ErrorOf(R"({"demo_loss": -1, "demo_data": "d.hdf5"})").find("'demo_loss'"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"demo_batch": 0})").find("'demo_batch'"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"demo_data": 3})").find("'demo_data'"), std::string::npos);
  EXPECT_EQ(ErrorOf(R"({"demo_loss": 0.5, "demo_data": "d.hdf5", "demo_per_task": 1, "demo_frames": 512})"), "");
  e = ErrorOf(R"({"synchronous": "yes"})");
  EXPECT_NE(e.find("'synchronous'"), std::string::npos) << e;
  EXPECT_NE(ErrorOf("[1, 2]").find("JSON object"), std::string::npos);
  EXPECT_NE(ErrorOf("{oops").find("not valid JSON"), std::string::npos);
}

// TttConfig::execution: one word for every task or one per task, each whole chunks, K steps
// of a chunk, or an ensemble decay; anything else is refused naming what is accepted.
TEST(TttConfig, ExecutionNamesEachTasksWayOfActing) {
  EXPECT_EQ(ErrorOf(R"({"execution": []})"), "");
  EXPECT_EQ(ErrorOf(R"({"execution": ["off"]})"), "");
  EXPECT_EQ(ErrorOf(R"({"execution": [0.5]})"), "");
  const std::string ten = R"(["0.5","off","1","0","off/4","0.5","-1","off/2","off/1","off"])";
  EXPECT_EQ(ErrorOf(R"({"execution": )" + ten + "}"), "");
  std::string e = ErrorOf(R"({"execution": ["sometimes"]})");
  EXPECT_NE(e.find("'execution'"), std::string::npos) << e;
  EXPECT_NE(e.find("off/4 or a decay in [-2, 2]"), std::string::npos) << e;
  EXPECT_NE(ErrorOf(R"({"execution": ["off/3"]})").find("'execution'"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"execution": [2.5]})").find("'execution'"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"execution": "off"})").find("wrong type"), std::string::npos);
  e = ErrorOf(R"({"execution": ["off", "0.5"]})");
  EXPECT_NE(e.find("one per task of object (10), got 2"), std::string::npos) << e;
  e = ErrorOf(R"({"execution": ["0.5"], "reward_peak": true, "peak_truncate": true})");
  EXPECT_NE(e.find("peak_truncate cuts a rollout at whole chunks"), std::string::npos) << e;

  TttConfig c;
  EXPECT_TRUE(c.ExecutionPerTask().empty()) << "the default: whole chunks";
  c.execution = {"off"};
  EXPECT_TRUE(c.ExecutionPerTask().empty());
  c.execution = {"0.5", "off", "1", "0", "off/4", "0.5", "-1", "off/2", "off/1", "off"};
  const std::vector<TttConfig::Execution> per = c.ExecutionPerTask();
  ASSERT_EQ(per.size(), 10u);
  EXPECT_EQ(per[0].execute_steps, 1);
  EXPECT_EQ(per[0].ensemble_decay, 0.5);
  EXPECT_TRUE(per[1].whole());
  EXPECT_EQ(per[4].execute_steps, 4);
  EXPECT_FALSE(per[4].ensemble_decay);
  EXPECT_EQ(per[6].ensemble_decay, -1.0);
  EXPECT_EQ(per[8].execute_steps, 1);
  EXPECT_FALSE(per[8].ensemble_decay);
  // The words round-trip through the configuration's JSON (what every process reads).
  const TttConfig back = TttConfig::FromJson(c.ToJson(), "run.json", TttConfig());
  EXPECT_EQ(back.execution, c.execution);
}

TEST(TttConfig, AMissingFileIsAClearError) {
  try {
    TttConfig::FromFile("/nonexistent/run.json");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/run.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace evolve
