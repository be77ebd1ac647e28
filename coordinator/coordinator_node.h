#pragma once
/// @file
/// CoordinatorNode: the body of evolve-coordinator (DESIGN.md sections 2 and 5.5). It owns
/// the run's plan: for every iteration, one GRPO group per task (G jobs from one test-time
/// init state, the horizon of the iteration's stage); it hands jobs to live actors (at most
/// jobs_per_actor each), retransmitting each until the actor acknowledges it; it learns from
/// the learner's status which jobs arrived and which groups finished, refills groups that
/// dynamic sampling dropped, and issues again the jobs of an actor that went silent
/// (heartbeats), of a job that timed out, or of a rollout the learner rejected as stale.
/// It republishes the stage (iteration, stage, horizon, weight version, done), and writes
/// metrics.jsonl (one line per iteration) and run_state.json into the run directory.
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

#include "coordinator/ttt_config.h"
#include "evolve/ack_t.hpp"
#include "evolve/heartbeat_t.hpp"
#include "evolve/job_t.hpp"
#include "evolve/learner_status_t.hpp"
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

/// What a finished iteration reports (one metrics.jsonl line).
struct CoordinatorIteration {
  int iteration = 0, stage = 0, horizon = 0;
  int64_t weight_version = 0;
  double mean_reward = 0;
  long critic_calls = 0;
  int rollouts = 0, groups_used = 0, groups_dropped = 0;
  long jobs_reissued = 0;
  double seconds = 0;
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
  struct Slot {
    int task = 0, attempt = 0;
    int64_t group_id = -1;
    bool resolved = false;
  };
  struct Job {
    job_t msg{};
    std::string actor;  // "" while queued
    bool done = false;
    Clock::time_point assigned_at;
    int rejections_handled = 0;
  };
  struct Actor {
    Clock::time_point seen;
    bool alive = true;
  };
  struct GroupInfo {
    int iteration = 0;
    size_t slot = 0;
    int attempt = 0;
    bool finished = false;
    std::vector<int64_t> jobs;
  };
  // An iteration in flight: its slots (one per task) and what its finished groups reported.
  struct Iteration {
    std::vector<Slot> slots;
    CoordinatorIteration metrics;
    double reward_sum = 0;
    Clock::time_point start;
    bool Complete() const;
  };

  void OnAck(const lcm::ReceiveBuffer*, const std::string&, const ack_t* msg);
  void OnHeartbeat(const lcm::ReceiveBuffer*, const std::string&, const heartbeat_t* msg);
  void OnStatus(const lcm::ReceiveBuffer*, const std::string&, const learner_status_t* msg);
  void StartIteration(int iteration);
  void NewGroup(int iteration, size_t slot);
  void MakeJobs(int iteration, size_t slot, int64_t group_id, int64_t first_job);
  void SaveState() const;
  void Requeue(int64_t job_id);
  void Dispatch();
  void CheckLiveness();
  void PublishStage(bool done);
  void WriteRunState(bool done) const;
  int HorizonOf(int task, int iteration) const;

  lcm::LCM* lcm_;
  CoordinatorNodeOptions options_;
  const TttConfig& config_;
  std::vector<int> tasks_;
  std::string job_channel_, stage_channel_;
  HeartbeatPublisher heartbeat_;
  RetransmitQueue retransmit_;
  std::map<int64_t, int64_t> seq_to_job_;
  std::map<int64_t, Job> jobs_;
  std::deque<int64_t> queue_;
  std::map<std::string, Actor> actors_;
  std::map<int64_t, GroupInfo> groups_;
  // Iterations started and not yet reported, oldest first. The next one starts as soon as
  // the current one has nothing left to hand out, so actors never wait at the boundary.
  std::map<int, Iteration> open_;
  int iteration_ = 0;       // oldest unreported iteration
  int next_iteration_ = 0;  // next to start
  Clock::time_point last_stage_{}, first_dispatch_ = Clock::now();
  int64_t learner_version_ = 0;
  bool learner_seen_ = false;
  std::string learner_;  // the learner followed
  Clock::time_point last_learner_status_{};
  long foreign_sender_ = 0;
  int64_t next_job_ = 0, next_group_ = 0, next_seq_ = 1;
  size_t round_robin_ = 0;
  long jobs_issued_ = 0, jobs_reissued_ = 0, actors_lost_ = 0, groups_used_ = 0, groups_dropped_ = 0, foreign_ = 0;
  std::ofstream metrics_;
  bool resumed_ = false;
  std::vector<std::shared_ptr<void>> subscriptions_;  // decoding ones, counting malformed messages
  long malformed_ = 0;
  mutable std::string last_state_;  ///< coordinator_state.json as last written
  mutable long state_writes_ = 0, write_failures_ = 0;
};

}  // namespace evolve
