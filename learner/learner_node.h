#pragma once
/// @file
/// LearnerNode: the body of evolve-learner (DESIGN.md section 2). It reassembles the
/// rollouts actors send (acknowledging each, de-duplicating by job id, rejecting those more
/// than max_staleness weight versions old and those that fail validation), gathers them
/// into groups of G, computes GRPO advantages with dynamic sampling (a group of equal
/// rewards is reported dropped, and the coordinator refills it), applies the update on a
/// worker thread while it keeps serving LCM, then broadcasts the new weights in paced
/// chunks, announces version and checksum in its status, answers resend requests, and
/// writes the checkpoint atomically. Its status (republished periodically; lossy) tells the
/// coordinator which jobs arrived and which groups finished.
///
/// In a synchronous run (TttConfig::synchronous) it takes only rollouts of the current
/// iteration sampled with its current weights, holds each used group until every slot of
/// the iteration is resolved (a used group, or a group dropped at the last refill), then
/// applies them in slot (task) order, one Adam step each, and broadcasts once: the weights
/// are then a function of the rollouts alone, not of the order they arrived in. With one
/// group per step and no trust region (the defaults) a step starts as soon as the slots
/// before it are resolved, while later groups are still rolled out; the steps, their order
/// and the weights are the same, and the iteration is still announced once, at its end.
///
/// An emergency stop (`evolve stop`) pauses it: no update starts until the resume (an
/// update in flight finishes); rollouts are still received and acknowledged.
///
/// The LCM handlers and all bookkeeping run on the thread that calls Run(); the update
/// worker touches only the parameters and the optimizer, and only while an update is in
/// flight.

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <memory>

#include <deque>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "evolve/chunk_t.hpp"
#include "evolve/heartbeat_t.hpp"
#include "evolve/learner_status_t.hpp"
#include "evolve/resend_t.hpp"
#include "evolve/stage_t.hpp"
#include "lcmtypes/chunking.h"
#include "lcmtypes/dedup_window.h"
#include "lcmtypes/estop_listener.h"
#include "lcmtypes/finished_group.h"
#include "lcmtypes/heartbeat_publisher.h"
#include "lcmtypes/paced_sender.h"
#include "lcmtypes/resend_coalescer.h"
#include "lcmtypes/time_shares.h"
#include "learner/grpo_update.h"
#include "learner/nn/adam.h"
#include "learner/rollout_log.h"
#include "learner/rollout_record.h"
#include "learner/vla_policy.h"

namespace evolve {

struct LearnerNodeOptions {
  std::string run_id;
  std::string sender;
  std::string out_dir;          ///< checkpoints, learner_state.json and rollouts.jsonl ("" : none)
  float lr = 1e-5f;
  float clip_norm = 1.0f;
  int epochs = 1;
  int lr_warmup_steps = 0;  ///< TttConfig::lr_warmup_steps
  double advantage_std_floor = 0.0;  ///< TttConfig::advantage_std_floor
  bool advantage_positive_only = false;  ///< TttConfig::advantage_positive_only
  double kl_beta = 0.0;  ///< TttConfig::kl_beta; the reference is the params given at construction
  double trust_region_kl = 0.0;  ///< TttConfig::trust_region_kl
  bool freeze_encoder = false;  ///< TttConfig::freeze_encoder
  int update_threads = 1;  ///< TttConfig::update_threads
  int max_staleness = 4;
  /// Synchronous GRPO (TttConfig::synchronous): `slot_tasks` (TttConfig::SlotTasks) and
  /// `refills` say when an iteration's slots are all resolved.
  bool synchronous = false;
  std::vector<int> slot_tasks;
  int refills = 2;
  /// Groups per Adam step (TttConfig::groups_per_step; 0: all of an iteration's).
  int groups_per_step = 1;
  bool gradient_surgery = false;  ///< TttConfig::gradient_surgery
  /// TttConfig::checkpoint_every: after every this many synchronous iterations the weights
  /// are also kept as out_dir/nn::IterationCheckpointName(iterations) (0: none).
  int checkpoint_every = 0;
  /// The run's reward mode: a rollout scored by another mode, or started from an init state
  /// outside the test-time seed range, is refused (rollouts_refused) and its job reissued.
  std::string reward_mode = "interval";
  int chunk_bytes = 60000;
  double pace_bytes_per_s = 100e6;  ///< TttConfig::pace_mb_per_s (1 GbE)
  double heartbeat_period_s = 0.5;
  double status_period_s = 0.25;
  double finish_timeout_s = 15;  ///< at the end: how long to serve actors still fetching weights
  /// Resend requests for one weight version are answered together, at most once per this
  /// interval, with the union of the chunks asked for.
  double resend_interval_s = 0.1;
};

class LearnerNode {
 public:
  /// Starts from `params` (version 0). `lcm` must outlive the node, handled by no other
  /// thread.
  LearnerNode(lcm::LCM* lcm, const VlaPolicy& policy, nn::Vec params, LearnerNodeOptions options);
  /// Serves until the coordinator declares the run done (then it writes the final
  /// checkpoint and serves actors fetching the final weights) or stop() returns true.
  /// Returns true when the run finished.
  bool Run(const std::function<bool()>& stop);

  /// Continues a run from the checkpoint this node's WriteCheckpoint left in out_dir
  /// (parameters, optimizer state, weight version, finished groups, accepted jobs): no
  /// update is lost or applied twice, no group counted twice. Returns false with `*error`
  /// when there is none or it does not fit this policy. Call before Run().
  bool Resume(std::string* error);

  /// Adds the demonstration anchor's behaviour cloning to every GRPO step (TttConfig::
  /// demo_loss); nullptr: none. Call before Run().
  void SetDemoAnchor(std::unique_ptr<DemoAnchor> anchor) { anchor_ = std::move(anchor); }

  int64_t weight_version() const { return version_; }
  int64_t weight_checksum() const { return checksum_; }
  const nn::Vec& params() const { return params_; }
  std::map<std::string, double> Counters() const;

 private:
  struct Member {
    int64_t job_id = 0;
    double reward = 0;
    int critic_calls = 0;
    RolloutResult rollout;
  };
  struct Group {
    int size = 0;
    float temperature = 0;  // the members' sampling temperature
    int iteration = 0, task = 0, attempt = 0;
    std::map<int, Member> members;  // by member index
    std::vector<double> advantages;  // once complete and used
  };
  void OnChunk(const chunk_t& msg);
  void OnResend(const resend_t& msg);
  void OnStage(const stage_t& msg);
  void OnHeartbeat(const heartbeat_t& msg);
  void AcceptRollout(const std::vector<uint8_t>& bytes, const std::string& sender, int64_t seq);
  /// Pops the next complete group: true when GRPO can learn from it (its advantages set);
  /// a group of equal rewards is recorded as dropped and erased. `task` and `attempt` say
  /// which slot try it was.
  bool NextReadyGroup(int64_t* id, int* task, int* attempt);
  void StartUpdateIfReady();
  /// Synchronous runs: resolves the slots of complete groups; once all are, applies the
  /// iteration's used groups in slot order.
  void StartSynchronousUpdate();
  void LaunchUpdate(std::vector<int64_t> groups);
  void FinishUpdate();
  /// Announces applied Adam steps (each a list of groups): a version each, the groups
  /// done, then the checkpoint, the broadcast and the status.
  void CommitSteps(std::vector<std::vector<int64_t>> steps);
  /// A synchronous run whose steps are one group each with no trust region (the defaults):
  /// each step can start as soon as the slots before it are resolved, while the later
  /// groups are still being rolled out, instead of after the iteration's last one.
  bool PipelinedSync() const {
    return options_.synchronous && options_.groups_per_step == 1 && options_.trust_region_kl == 0;
  }
  void Broadcast();
  void ServeResends();
  void PublishStatus();
  /// policy_latest.ckpt (weights, optimizer, and the state below), then learner_state.json.
  void WriteCheckpoint();
  /// After a synchronous iteration: with checkpoint_every, the weights as
  /// nn::IterationCheckpointName(iterations done) when that count is a multiple of it.
  void KeepIterationWeights();
  /// learner_state.json alone (atomic, a few kB): what changes between updates (groups
  /// dropped, slots resolved), for a restarted learner at the same weight version.
  void WriteState();
  /// Finished groups, accepted jobs (of closed groups), the synchronous iteration and its
  /// slots resolved by a drop.
  nlohmann::json StateJson() const;

  lcm::LCM* lcm_;
  const VlaPolicy& policy_;
  nn::Vec params_;
  std::unique_ptr<DemoAnchor> anchor_;  // touched by the update worker only while an update is in flight
  nn::Vec ref_params_;  // the params given at construction (the SFT start), kept when kl_beta > 0
  LearnerNodeOptions options_;
  nn::Adam adam_;
  VlaPolicy::Workspace ws_;
  std::string weights_channel_, status_channel_, ack_channel_;
  HeartbeatPublisher heartbeat_;
  ChunkAssembler rollouts_{64};
  DedupWindow<int64_t> accepted_jobs_{1 << 20};
  std::vector<int64_t> accepted_order_;  // every accepted job id, for the checkpoint
  std::unique_ptr<RolloutLog> rollout_log_;  // every accepted rollout, for the offline audit
  std::map<int64_t, Group> groups_;
  std::deque<int64_t> ready_;          // complete groups waiting for the update worker
  std::future<void> update_;           // the update in flight
  double update_seconds_ = 0;          // its duration, written by the worker (read after get())
  TrustRegionStats update_trust_;      // what its trust region did, likewise
  TrustRegionStats trust_;             // summed over the run's updates
  SurgeryStats update_surgery_;        // what gradient surgery did in the running update
  SurgeryStats surgery_;               // summed over the run's updates
  TimeShares times_;  // receive, update (on the worker), broadcast; the rest waits
  std::vector<std::vector<int64_t>> updating_steps_;  // its Adam steps' groups, in the order applied
  // Synchronous runs: the iteration being gathered, and per slot task: resolved, and the
  // used group held for the iteration's update (-1: resolved by a drop at the last refill).
  int sync_iteration_ = 0;
  std::map<int, int64_t> sync_resolved_;
  // PipelinedSync: the next slot to apply, and the steps of this iteration applied so far
  // (announced together at its end).
  size_t sync_next_ = 0;
  std::vector<std::vector<int64_t>> sync_steps_;
  long steps_overlapped_ = 0;  // of them, started while a later slot was open (counted)
  std::deque<FinishedGroup> done_;
  std::deque<int64_t> rejected_;
  std::map<std::string, int64_t> actor_versions_;  // from heartbeats, for the end of the run
  std::map<std::string, std::chrono::steady_clock::time_point> actor_seen_;
  std::shared_ptr<const std::vector<chunk_t>> weight_chunks_;  ///< the newest set, shared with the sender
  ResendCoalescer resends_;
  int64_t version_ = 0, checksum_ = 0, next_seq_ = 1;
  bool run_done_ = false;
  long accepted_ = 0, duplicate_ = 0, stale_ = 0, invalid_ = 0, refused_ = 0, foreign_ = 0;
  std::chrono::steady_clock::time_point last_status_{};
  std::vector<std::shared_ptr<void>> subscriptions_;  // decoding ones, counting malformed messages
  long malformed_ = 0;
  std::unique_ptr<EstopListener> estop_;  // while stopped: no update starts (ready groups wait)
  std::unique_ptr<PacedSender> sender_;  // last: stops (after sending what is queued) before the rest goes
};

}  // namespace evolve
