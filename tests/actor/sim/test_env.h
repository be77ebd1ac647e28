#pragma once
// Test helper: the SimEnv of a benchmark task, failing the test when it does not build.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "actor/sim/sim_env.h"
#include "actor/sim/suites.h"

namespace evolve::testing {

inline std::unique_ptr<SimEnv> MakeEnv(const std::string& suite, int task, int render_size = 128) {
  std::string error;
  auto env = SimEnv::Create(FindTask(suite, task), &error, render_size);
  EXPECT_NE(env, nullptr) << error;
  return env;
}

}  // namespace evolve::testing
