#pragma once
/// @file
/// RunMonitor: what `evolve monitor` shows, built from a run's LCM traffic alone (so it
/// works from any machine on the network, and from a log played back with lcm-logplayer):
/// every process with its role, host, pid, state, age of its last heartbeat, weight version
/// and throughput; the run's iteration, stage, horizon, weight version, recent mean reward
/// and critic calls; processes that went silent are marked. Times are taken from the
/// messages' own utime, so a played-back log shows what was shown live. Per iteration it
/// keeps the curves (mean reward, critic calls, rollouts/s of the groups the learner
/// finished for that iteration, from the iteration's start to its last group), and per actor the latest
/// camera frame (frame_t, when the run publishes them). The handlers run inside the caller's
/// lcm.handle(); Snapshot, Render and Frame may be called from other threads (a mutex).

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "evolve/frame_t.hpp"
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
  /// Also "history": [{iteration, mean_reward, critic_calls, rollouts, rollouts_per_s}] and
  /// "frames": [{sender, suite, task, step, progress, age_s, bytes}] per run.
  nlohmann::json Snapshot() const;
  /// The latest JPEG of actor `sender` of run `run_id`; false when there is none.
  bool Frame(const std::string& run_id, const std::string& sender, std::string* jpeg) const;
  long messages() const;

 private:
  struct Process {
    heartbeat_t last{};
    int64_t first_utime = 0;
    double first_value = 0;  // of the rate counter, at the first heartbeat
  };
  struct Point {  // one iteration's curves
    double reward_sum = 0;
    long rollouts = 0, critic_calls = 0;
    int64_t first_utime = 0, end_utime = 0;  // the learner's finish times of its first and last group
  };
  struct Run {
    std::map<std::string, Process> processes;
    std::map<int, Point> history;
    // Group ids already counted, the newest 4096 only (run_monitor.cc): a learner's status lists its
    // last 256 finished groups, so an id older than that never comes again (bounded memory
    // on a run of any length).
    std::set<int64_t> counted_groups;
    std::deque<int64_t> counted_order;
    std::map<int, int64_t> iteration_start;  // the coordinator's start of each iteration (stage_t)
    std::map<std::string, frame_t> frames;  // latest per actor
    stage_t stage{};
    bool has_stage = false;
    learner_status_t status{};
    bool has_status = false;
  };
  void OnHeartbeat(const heartbeat_t& m);
  void OnStage(const stage_t& m);
  void OnStatus(const learner_status_t& m);
  void OnFrame(const frame_t& m);
  nlohmann::json SnapshotLocked() const;
  void Seen(int64_t utime);

  std::string run_id_;
  double silent_after_s_;
  std::map<std::string, Run> runs_;
  int64_t now_utime_ = 0;  // the newest utime of any message
  long messages_ = 0, malformed_ = 0;
  mutable std::mutex mu_;
  std::vector<std::shared_ptr<void>> subscriptions_;
};

/// The counter whose rate shows a role's throughput ("jobs_done" for actors, ...).
std::string RateCounter(const std::string& role);

}  // namespace evolve::cli
