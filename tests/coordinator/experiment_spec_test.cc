// The experiments as data: the six built-in tables with unique cell ids and the paper's
// figures, seed lists, and a spec file's errors naming the key and what it accepts.
#include <gtest/gtest.h>

#include <set>

#include "coordinator/experiment_spec.h"

namespace evolve {
namespace {

TEST(ExperimentSpec, TheBuiltinsAreThePapersTablesWithThreeSeedsAndUniqueCells) {
  std::map<std::string, size_t> cells;
  for (const auto& e : BuiltinExperiments()) {
    std::set<std::string> ids;
    for (const auto& c : e.cells) EXPECT_TRUE(ids.insert(c.Id()).second) << e.name << " " << c.Id();
    cells[e.name] = e.cells.size();
  }
  EXPECT_EQ(cells, (std::map<std::string, size_t>{{"crosstask", 3}, {"horizon", 9}, {"oneshot", 12},
                                                   {"oracle", 12}, {"sampling", 12}, {"sft50", 12}}));
  const auto& oneshot = BuiltinExperiments()[1];
  EXPECT_EQ(oneshot.paper.at("SFT + TTT|long"), "15.1 -> 37.1");
  EXPECT_EQ(oneshot.cells[0].Id(), "spatial_1demo_interval_s0");
  EXPECT_EQ(oneshot.RecordPerTask(oneshot.cells[0]), 10);  // 10 recorded, SFT on 1, as the main job
  const auto& cross = BuiltinExperiments()[2];
  EXPECT_EQ(cross.cells[0].Id(), "object_from_long_50demo_interval_s0");
  EXPECT_EQ(cross.cells[0].critic_suite, "long") << "the critic never saw object";
}

TEST(ExperimentSpec, SeedListsParseOrSayWhy) {
  std::vector<int> s;
  std::string error;
  ASSERT_TRUE(ParseSeedList("0,2,5", &s, &error));
  EXPECT_EQ(s, (std::vector<int>{0, 2, 5}));
  ASSERT_TRUE(ParseSeedList("1-3", &s, &error));
  EXPECT_EQ(s, (std::vector<int>{1, 2, 3}));
  for (const char* bad : {"", "a", "1,,2", "3-1", "1.5", "-1", "1000"}) {
    EXPECT_FALSE(ParseSeedList(bad, &s, &error)) << bad;
    EXPECT_NE(error.find("does not parse"), std::string::npos) << error;
  }
}

TEST(ExperimentSpec, AFileSpecExpandsSeedsAndItsErrorsNameTheKey) {
  ExperimentSpec e;
  std::string error;
  ASSERT_TRUE(ParseExperimentSpec(R"({"name": "tiny", "trials": 1, "ttt": {"iterations": 1},
      "cells": [{"suite": "object"}, {"suite": "long", "demos_per_task": 50, "reward": "binary", "horizon_stages": false}],
      "seeds": "0-1"})", "tiny.json", &e, &error)) << error;
  ASSERT_EQ(e.cells.size(), 4u);
  EXPECT_EQ(e.cells[3].Id(), "long_50demo_binary_fullhorizon_s1");
  EXPECT_EQ(e.trials, 1);
  EXPECT_EQ(e.ttt_overrides, R"({"iterations":1})");
  EXPECT_EQ(e.critic_members, 1);
  ASSERT_TRUE(ParseExperimentSpec(R"({"name": "ens", "critic_members": 3, "cells": [{"suite": "long"}]})", "ens.json", &e,
                                  &error)) << error;
  EXPECT_EQ(e.critic_members, 3);
  EXPECT_EQ(e.sft_hidden, 0) << "the pinned width unless a spec names one";
  ASSERT_TRUE(ParseExperimentSpec(R"({"name": "w", "sft_hidden": 384, "cells": [{"suite": "long"}]})", "w.json", &e, &error))
      << error;
  EXPECT_EQ(e.sft_hidden, 384);
  EXPECT_EQ(e.critic_policy_rollouts, 0);
  EXPECT_EQ(e.critic_failure_fraction, -1);
  ASSERT_TRUE(ParseExperimentSpec(
      R"({"name": "pol", "critic_policy_rollouts": 16, "critic_failure_fraction": 0.4, "cells": [{"suite": "long"}]})",
      "pol.json", &e, &error)) << error;
  EXPECT_EQ(e.critic_policy_rollouts, 16);
  EXPECT_DOUBLE_EQ(e.critic_failure_fraction, 0.4);
  EXPECT_EQ(e.critic_policy_success_hold, 0);
  ASSERT_TRUE(ParseExperimentSpec(
      R"({"name": "hold", "critic_policy_rollouts": 16, "critic_policy_success_hold": 32, "cells": [{"suite": "long"}]})",
      "hold.json", &e, &error)) << error;
  EXPECT_EQ(e.critic_policy_success_hold, 32);
  EXPECT_EQ(e.critic_policy_temperature, -1);
  ASSERT_TRUE(ParseExperimentSpec(
      R"({"name": "t", "critic_policy_rollouts": 48, "critic_policy_temperature": 0.5, "cells": [{"suite": "long"}]})",
      "t.json", &e, &error)) << error;
  EXPECT_DOUBLE_EQ(e.critic_policy_temperature, 0.5);
  EXPECT_EQ(e.critic_mismatch_fraction, -1);
  ASSERT_TRUE(ParseExperimentSpec(
      R"({"name": "mm", "critic_failure_fraction": 0.4, "critic_mismatch_fraction": 0.2, "cells": [{"suite": "spatial"}]})",
      "mm.json", &e, &error)) << error;
  EXPECT_DOUBLE_EQ(e.critic_mismatch_fraction, 0.2);
  EXPECT_FALSE(e.critic_wrong_object);
  ASSERT_TRUE(ParseExperimentSpec(R"({"name": "wo", "critic_wrong_object": true, "cells": [{"suite": "spatial"}]})",
                                  "wo.json", &e, &error)) << error;
  EXPECT_TRUE(e.critic_wrong_object);
  EXPECT_EQ(e.critic_image, 0);
  ASSERT_TRUE(ParseExperimentSpec(R"({"name": "i", "critic_image": 128, "cells": [{"suite": "spatial"}]})", "i.json", &e,
                                  &error)) << error;
  EXPECT_EQ(e.critic_image, 128);
  EXPECT_EQ(e.continues, "");
  ASSERT_TRUE(ParseExperimentSpec(R"({"name": "more", "continues": "less", "cells": [{"suite": "long"}]})", "more.json", &e,
                                  &error)) << error;
  EXPECT_EQ(e.continues, "less");
  const std::pair<const char*, const char*> bad[] = {
      {R"({"name": "x", "continues": "x", "cells": [{"suite": "object"}]})", "'continues': names this experiment itself ('x')"},
      {R"({"name": "x", "continues": 3, "cells": [{"suite": "object"}]})", "'continues': an experiment name is required, got 3"},
      {R"({"name": "x", "continues": "../y", "cells": [{"suite": "object"}]})", "'continues': an experiment name (letters, digits, '_' and '-'), got '../y'"},
      {R"({"name": "x", "critic_image": 96, "cells": [{"suite": "object"}]})", "'critic_image': 32, 64 or 128 (pixels; they divide the 128 px camera frames) is required, got 96"},
      {R"({"name": "x", "critic_wrong_object": 1, "cells": [{"suite": "object"}]})", "'critic_wrong_object': true or false is required, got 1"},
      {R"({"name": "x", "critic_mismatch_fraction": 0.6, "cells": [{"suite": "object"}]})", "'critic_mismatch_fraction': a number in [0, 0.5] is required, got 0.6"},
      {R"({"name": "x", "critic_failure_fraction": 0.9, "critic_mismatch_fraction": 0.1, "cells": [{"suite": "object"}]})", "'critic_mismatch_fraction': with critic_failure_fraction 0.9 the two must sum below 0.95, got 0.1"},
      {R"({"cells": [{"suite": "object"}]})", "'name': a non-empty string is required"},
      {R"({"name": "x y", "cells": [{"suite": "object"}]})", "letters, digits"},
      {R"({"name": "x", "cells": []})", "'cells': a non-empty array"},
      {R"({"name": "x", "cells": [{"suite": "kitchen"}]})", "'cells[0]': an object with suite spatial, object, goal or long"},
      {R"({"name": "x", "trials": 80, "cells": [{"suite": "object"}]})", "'trials': an integer in [1, 50] is required, got 80"},
      {R"({"name": "x", "iters": 3, "cells": [{"suite": "object"}]})", "'iters': unknown key"},
      {R"({"name": "x", "critic_members": 5, "cells": [{"suite": "object"}]})", "'critic_members': an integer in [1, 4] is required, got 5"},
      {R"({"name": "x", "sft_hidden": 5000, "cells": [{"suite": "object"}]})", "'sft_hidden': an integer in [0, 4096] is required, got 5000"},
      {R"({"name": "x", "critic_policy_rollouts": -1, "cells": [{"suite": "object"}]})", "'critic_policy_rollouts': an integer in [0, 1000] is required, got -1"},
      {R"({"name": "x", "critic_policy_success_hold": 32, "cells": [{"suite": "object"}]})", "'critic_policy_success_hold': holds the policy's successful rollouts, so critic_policy_rollouts > 0 is required"},
      {R"({"name": "x", "critic_policy_rollouts": 4, "critic_policy_success_hold": 65, "cells": [{"suite": "object"}]})", "'critic_policy_success_hold': an integer in [0, 64] is required, got 65"},
      {R"({"name": "x", "critic_policy_temperature": 0.5, "cells": [{"suite": "object"}]})", "'critic_policy_temperature': samples the policy's rollouts, so critic_policy_rollouts > 0 is required"},
      {R"({"name": "x", "critic_policy_rollouts": 4, "critic_policy_temperature": 0, "cells": [{"suite": "object"}]})", "'critic_policy_temperature': a number in (0, 10] is required, got 0"},
      {R"({"name": "x", "iters": 3, "cells": [{"suite": "long"}]})", "accepted: name, title, cells, seeds, paper, critic_eval"},
      {R"({"name": "x", "critic_failure_fraction": 0.95, "cells": [{"suite": "object"}]})", "'critic_failure_fraction': a number in [0, 0.9] is required, got 0.95"},
      {R"({"name": "x", "seeds": "a", "cells": [{"suite": "object"}]})", "'seeds': seed list 'a' does not parse"},
      {R"({"name": "x", "cells": [{"suite": "object"}, {"suite": "object"}]})", "appears twice"},
      {"{not json", "tiny.json: not JSON"}};
  for (const auto& [text, want] : bad) {
    EXPECT_FALSE(ParseExperimentSpec(text, "tiny.json", &e, &error)) << text;
    EXPECT_NE(error.find(want), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace evolve
