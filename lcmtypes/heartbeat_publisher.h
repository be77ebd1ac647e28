#pragma once
/// @file
/// HeartbeatPublisher: the lossy liveness stream every process publishes on
/// EVOLVE_<RUN>_HEARTBEAT (DESIGN.md section 2): role, host, pid, state, weight version,
/// load and named counters, at a fixed period and on demand (a state change). Also the
/// process-id convention "<role>-<host>-<pid>" and the wall clock in microseconds. Not
/// thread-safe; the lcm::LCM must outlive it.

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdint>
#include <map>
#include <string>

namespace evolve {

/// Microseconds since the Unix epoch.
int64_t NowMicros();
/// "<role>-<host>-<pid>".
std::string ProcessId(const std::string& role);
/// This machine's host name.
std::string HostName();

class HeartbeatPublisher {
 public:
  HeartbeatPublisher(lcm::LCM* lcm, std::string run_id, std::string role, std::string sender, double period_s);
  /// Publishes when a period has passed since the last one (or `force`).
  void Maybe(const std::string& state, int64_t weight_version, float load, const std::map<std::string, double>& counters,
             bool force = false);
  /// True when a period has passed since the last heartbeat (Maybe would publish).
  bool Due() const { return std::chrono::steady_clock::now() - last_ >= period_; }
  const std::string& sender() const { return sender_; }

 private:
  lcm::LCM* lcm_;
  std::string run_id_, role_, sender_, host_, channel_;
  std::chrono::duration<double> period_;
  std::chrono::steady_clock::time_point last_{};
  int64_t seq_ = 0;
};

}  // namespace evolve
