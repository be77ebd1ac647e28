#pragma once
/// @file
/// CoordinatorNode: the body of evolve-coordinator (DESIGN.md sections 2 and 5.5): the LCM
/// wiring of the run's plan. The plan itself (groups, slots, refills, reissue, the
/// iteration boundary, the horizon stage) is RunPlan, pure logic; its persistence is
/// CoordinatorState. The node feeds the plan the actors' heartbeats and the learner's
/// status, sends the jobs it hands out (retransmitting each until the actor acknowledges
/// it), republishes the stage (iteration, stage, horizon, weight version, done), and writes
/// metrics.jsonl (one line per iteration) and run_state.json into the run directory.
///
/// An emergency stop (`evolve stop`) pauses it: no job is handed out and no iteration
/// starts, and the plan's clock stands still (no actor is declared lost, no job times out)
/// until the resume; the run then goes on from where it stood.
///
/// The coordinator never sees a rollout or a reward of its own: only the learner's group
/// sums. One thread: every handler runs inside Run().

#include <lcm/lcm-cpp.hpp>

#include <memory>

#include <chrono>
#include <deque>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "coordinator/coordinator_state.h"
#include "coordinator/run_plan.h"
#include "coordinator/ttt_config.h"
#include "evolve/ack_t.hpp"
#include "evolve/heartbeat_t.hpp"
#include "evolve/job_t.hpp"
#include "evolve/learner_status_t.hpp"
#include "lcmtypes/estop_listener.h"
#include "lcmtypes/heartbeat_publisher.h"
#include "lcmtypes/retransmit_queue.h"

namespace evolve {

struct CoordinatorNodeOptions {
  std::string run_id;
  std::string sender;
  std::string out_dir;  ///< metrics.jsonl and run_state.json ("" : none)
  TttConfig config;
  double done_publish_s = 2.0;  ///< how long the final "done" stage is republished
};

class CoordinatorNode {
 public:
  /// `lcm` must outlive the node, handled by no other thread.
  CoordinatorNode(lcm::LCM* lcm, CoordinatorNodeOptions options);
  /// Runs every iteration (calling `report` after each) and announces the end. Returns
  /// true when the run finished, false when stop() ended it first.
  bool Run(const std::function<bool()>& stop, const std::function<void(const CoordinatorIteration&)>& report = {});

  /// Continues a run from the coordinator_state.json this node keeps in out_dir (written
  /// atomically at every change of the plan): the iterations in flight, their groups and
  /// refills. Jobs of unfinished groups are handed out again; the learner's status says
  /// which it already holds, and it refuses duplicates, so nothing runs into a group twice.
  /// Returns false with `*error` when there is no state. Call before Run().
  bool Resume(std::string* error);

  std::map<std::string, double> Counters() const;

 private:
  using Clock = std::chrono::steady_clock;
  void OnAck(const ack_t& m);
  void OnHeartbeat(const heartbeat_t& m);
  void OnStatus(const learner_status_t& m);
  void SaveState();
  void PublishStage(bool done);
  void WriteRunState(bool done);
  /// The plan's clock: steady time less the time spent stopped.
  Clock::time_point PlanNow();

  lcm::LCM* lcm_;
  CoordinatorNodeOptions options_;
  const TttConfig& config_;
  std::string job_channel_, stage_channel_;
  HeartbeatPublisher heartbeat_;
  RetransmitQueue retransmit_;
  RunPlan plan_;
  CoordinatorState state_;
  Clock::time_point last_stage_{};
  // The iteration the stage last announced and when this process first announced it (its
  // iteration_utime: the same in every republished stage, so a listener that lost the
  // first one still gets the iteration's start).
  int stage_iteration_ = -1;
  int64_t stage_iteration_utime_ = 0;
  long foreign_ = 0;
  std::ofstream metrics_;
  bool resumed_ = false;
  std::vector<std::shared_ptr<void>> subscriptions_;  // decoding ones, counting malformed messages
  long malformed_ = 0;
  long write_failures_ = 0;
  std::unique_ptr<EstopListener> estop_;
  bool paused_ = false;
  Clock::time_point pause_start_{};
  Clock::duration paused_total_{};
};

}  // namespace evolve
