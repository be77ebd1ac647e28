#include "actor/job_check.h"

#include <algorithm>
#include <cmath>

#include "actor/sim/init_states.h"

namespace evolve {

std::string CheckJob(const job_t& job, const JobLimits& limits) {
  if (job.reward_mode != limits.reward) {
    return "reward mode '" + job.reward_mode + "', but this actor is configured for '" + limits.reward + "'" +
           (job.reward_mode == "oracle" ? " (the oracle reward is allowed only in a run configured for it)" : "");
  }
  const uint64_t lo = SeedRangeBase(SeedUse::kTtt), hi = lo + kSeedRangeSize;
  if (job.init_seed < 0 || static_cast<uint64_t>(job.init_seed) < lo || static_cast<uint64_t>(job.init_seed) >= hi) {
    return "init seed " + std::to_string(job.init_seed) + " outside the test-time range [" + std::to_string(lo) + ", " +
           std::to_string(hi) + ")" + (job.init_seed >= 0 && job.init_seed < kEvalInitStates ? " (an evaluation state)" : "");
  }
  if (job.suite != limits.suite) return "suite '" + job.suite + "', configured '" + limits.suite + "'";
  if (!limits.tasks.empty() && std::find(limits.tasks.begin(), limits.tasks.end(), job.task) == limits.tasks.end())
    return "task " + std::to_string(job.task) + " is not one of the run's tasks";
  if (!(std::fabs(job.tau - limits.tau) <= 1e-6))
    return "tau " + std::to_string(job.tau) + ", configured " + std::to_string(limits.tau);
  if (!(std::fabs(job.temperature - limits.temperature) <= 1e-6f))
    return "temperature " + std::to_string(job.temperature) + ", configured " + std::to_string(limits.temperature);
  if (job.horizon < 1 || job.horizon > limits.max_horizon)
    return "horizon " + std::to_string(job.horizon) + " outside [1, " + std::to_string(limits.max_horizon) + "]";
  return "";
}

}  // namespace evolve
