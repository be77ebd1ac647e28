#pragma once
/// @file
/// RunMonitor: what `evolve monitor` shows, built from a run's LCM traffic alone (so it
/// works from any machine on the network, and from a log played back with lcm-logplayer):
/// every process with its role, host, pid, state, age of its last heartbeat, weight version
/// and throughput; the run's iteration, stage, horizon, weight version, recent mean reward
/// and critic calls; processes that went silent are marked. Times are taken from the
/// messages' own utime, so a played-back log shows what was shown live. One thread: the
/// handlers run inside the caller's lcm.handle().

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "evolve/heartbeat_t.hpp"
#include "evolve/learner_status_t.hpp"
#include "evolve/stage_t.hpp"

namespace evolve::cli {

class RunMonitor {
 public:
  /// `run_id` "" watches every run on the network. `silent_after_s`: a process unheard of
  /// for longer is marked silent.
  RunMonitor(lcm::LCM* lcm, std::string run_id, double silent_after_s);
  /// The dashboard as text (one screen).
  std::string Render() const;
  /// The same as JSON: {"runs": {run: {"iteration", "stage", "horizon", "weight_version",
  /// "mean_reward", "critic_calls", "done", "processes": [{sender, role, host, pid, state,
  /// silent, last_heartbeat_age_s, weight_version, rate, rate_counter}]}}}.
  nlohmann::json Snapshot() const;
  long messages() const { return messages_; }

 private:
  struct Process {
    heartbeat_t last{};
    int64_t first_utime = 0;
    double first_value = 0;  // of the rate counter, at the first heartbeat
  };
  struct Run {
    std::map<std::string, Process> processes;
    stage_t stage{};
    bool has_stage = false;
    learner_status_t status{};
    bool has_status = false;
  };
  void OnHeartbeat(const lcm::ReceiveBuffer*, const std::string&, const heartbeat_t* m);
  void OnStage(const lcm::ReceiveBuffer*, const std::string&, const stage_t* m);
  void OnStatus(const lcm::ReceiveBuffer*, const std::string&, const learner_status_t* m);
  void Seen(int64_t utime);

  std::string run_id_;
  double silent_after_s_;
  std::map<std::string, Run> runs_;
  int64_t now_utime_ = 0;  // the newest utime of any message
  long messages_ = 0, malformed_ = 0;
  std::vector<std::shared_ptr<void>> subscriptions_;
};

/// The counter whose rate shows a role's throughput ("jobs_done" for actors, ...).
std::string RateCounter(const std::string& role);

}  // namespace evolve::cli
