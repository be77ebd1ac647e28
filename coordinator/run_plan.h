#pragma once
/// @file
/// RunPlan: the plan of a distributed TTT run as pure logic, with no LCM and an explicit
/// clock (DESIGN.md sections 2 and 5.5). For every iteration it holds one slot per task;
/// a slot is filled by a GRPO group of G jobs from one test-time init state at the
/// iteration's stage horizon, and refilled (a new group, the next init state) when dynamic
/// sampling drops the group, up to `refills` times. Jobs go to live actors, at most
/// jobs_per_actor each; the jobs of an actor that goes silent or stops, of a job that timed
/// out, and of a rollout the learner rejected are handed out again. The next iteration
/// starts as soon as the current one has nothing left to hand out (at most one ahead; in a
/// synchronous run only once the current one is reported, and all its jobs run with the
/// weights it started with), and an iteration is reported when every slot is resolved. The learner's status is the only
/// source of progress: the plan never sees a rollout or a reward of its own.
///
/// CoordinatorNode wires it to LCM (coordinator_node.h); CoordinatorState persists it
/// (coordinator_state.h). Not thread-safe: one owner.

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "coordinator/ttt_config.h"
#include "evolve/job_t.hpp"
#include "evolve/learner_status_t.hpp"

namespace evolve {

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

class RunPlan {
 public:
  using Clock = std::chrono::steady_clock;
  /// `config` must outlive the plan; it is validated (std::invalid_argument).
  RunPlan(const TttConfig& config, std::string run_id, std::string sender);

  /// Called with a job's delivery sequence number when it need not be delivered any more
  /// (reissued elsewhere, or its group finished): the node stops retransmitting it.
  void set_on_cancel(std::function<void(int64_t seq)> f) { on_cancel_ = std::move(f); }

  /// A heartbeat of actor `actor` (`stopping`: it is leaving; its jobs go to others).
  void ActorHeard(const std::string& actor, bool stopping, Clock::time_point now);
  /// A learner status of this run. Returns false when it comes from a second learner while
  /// the followed one is still heard (ignored); a learner silent for 5 s is replaced, and
  /// the unfinished groups' jobs run again.
  bool LearnerStatus(const learner_status_t& status, Clock::time_point now);
  /// Actors silent for actor_timeout_s are lost (their jobs reissued); jobs unfinished for
  /// job_timeout_s are reissued.
  void CheckLiveness(Clock::time_point now);
  /// Starts the first iteration (a new run) or the next one when nothing is left to hand
  /// out. Returns true when it started one.
  bool MaybeStartIteration(Clock::time_point now);
  /// Hands queued jobs to live actors (round robin, at most jobs_per_actor outstanding
  /// each) once a learner has been heard; each returned job carries its target, a new
  /// delivery sequence number and the weight version to run.
  std::vector<job_t> Dispatch(Clock::time_point now, int64_t utime);
  /// The oldest open iteration when every slot of it is resolved: its metrics (seconds
  /// measured to `now`), and it is closed.
  std::optional<CoordinatorIteration> TakeFinishedIteration(Clock::time_point now);

  bool finished() const { return iteration_ >= config_.iterations; }
  /// The oldest unreported iteration.
  int iteration() const { return iteration_; }
  int64_t learner_version() const { return learner_version_; }
  /// The stage and the largest horizon over the tasks at iteration `i`.
  int StageOf(int i) const { return config_.horizon.Stage(i); }
  int MaxHorizonOf(int i) const;
  size_t actors_seen() const { return actors_.size(); }
  long actors_live() const;
  size_t queued() const { return queue_.size(); }
  size_t num_groups() const { return groups_.size(); }
  long groups_unfinished() const;
  size_t num_jobs() const { return jobs_.size(); }
  long jobs_issued() const { return jobs_issued_; }
  long jobs_reissued() const { return jobs_reissued_; }
  long actors_lost() const { return actors_lost_; }
  long groups_used() const { return groups_used_; }
  long groups_dropped() const { return groups_dropped_; }
  long foreign_sender() const { return foreign_sender_; }
  /// When the first job was handed out (the run's elapsed time counts from it).
  Clock::time_point first_dispatch() const { return first_dispatch_; }

 private:
  friend class CoordinatorState;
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
    int64_t sample_version = -1;  // the learner's version at its first dispatch (synchronous runs sample with it)
    Clock::time_point start;
    bool Complete() const;
  };

  int HorizonOf(int task, int iteration) const;
  void StartIteration(int iteration, Clock::time_point now);
  void NewGroup(int iteration, size_t slot);
  void MakeJobs(int iteration, size_t slot, int64_t group_id, int64_t first_job);
  void Requeue(int64_t job_id);
  void Cancel(int64_t seq) {
    if (on_cancel_) on_cancel_(seq);
  }
  /// Drops queued copies of jobs that are done.
  void PruneQueue();

  const TttConfig& config_;
  std::string run_id_, sender_;
  std::vector<int> tasks_;
  std::function<void(int64_t)> on_cancel_;
  std::map<int64_t, Job> jobs_;
  std::deque<int64_t> queue_;
  std::map<std::string, Actor> actors_;
  std::map<int64_t, GroupInfo> groups_;
  // Iterations started and not yet reported, oldest first. The next one starts as soon as
  // the current one has nothing left to hand out, so actors never wait at the boundary.
  std::map<int, Iteration> open_;
  int iteration_ = 0;       // oldest unreported iteration
  int next_iteration_ = 0;  // next to start
  int64_t learner_version_ = 0;
  bool learner_seen_ = false;
  std::string learner_;  // the learner followed
  Clock::time_point last_learner_status_{}, first_dispatch_{};
  int64_t next_job_ = 0, next_group_ = 0, next_seq_ = 1;
  size_t round_robin_ = 0;
  long jobs_issued_ = 0, jobs_reissued_ = 0, actors_lost_ = 0, groups_used_ = 0, groups_dropped_ = 0;
  long foreign_sender_ = 0;
};

}  // namespace evolve
