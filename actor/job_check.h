#pragma once
/// @file
/// JobLimits and CheckJob: what an actor agrees to run. A job names its reward mode, τ, init
/// seed, horizon and sampling temperature; an actor runs it only when each is what its own
/// configuration allows, so a forged or mistaken job cannot make it use the oracle reward
/// (the simulator's success, never a TTT reward unless the run is the oracle baseline) or
/// train on an evaluation init state. Plain data and a pure function; thread-safe.

#include <string>
#include <vector>

#include "evolve/job_t.hpp"

namespace evolve {

/// The actor's own configuration of the run, against which every job is checked.
struct JobLimits {
  std::string suite = "object";
  std::vector<int> tasks;          ///< allowed task indices (empty: every task of the suite)
  std::string reward = "interval";  ///< the run's reward mode; "oracle" only when configured so
  double tau = 0.95;
  float temperature = 1.0f;
  int max_horizon = 0;             ///< the most control steps a job may ask for (> 0)
};

/// "" when `job` is within `limits`, else why it is refused (naming the field, the job's
/// value and what is allowed). The init seed must lie in the test-time range of
/// actor/sim/init_states.h, never an evaluation, demonstration or critic state.
std::string CheckJob(const job_t& job, const JobLimits& limits);

}  // namespace evolve
