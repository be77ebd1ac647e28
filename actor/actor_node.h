#pragma once
/// @file
/// ActorNode: the body of evolve-actor (DESIGN.md section 2). It takes the rollout jobs the
/// coordinator addresses to it (acknowledging each; retransmitted copies are
/// re-acknowledged and ignored), runs each with the newest whole, checksum-verified weights it holds (never a
/// partial set: weights arrive as chunks and are adopted only between rollouts), asks the
/// critic pool every Δ_check steps through CriticClient, and sends the finished rollout to
/// the learner in paced chunks, retransmitted until the learner acknowledges it. Up to
/// `envs` queued jobs of one task run together in lockstep (LockstepRollouts), each rollout
/// the same as it would be alone. It
/// publishes heartbeats with its state, weight version and counters, and fetches missing
/// weight chunks when the learner announces a version it lacks.
///
/// The simulator's success is read only for jobs whose reward mode is "oracle" (see
/// scored_rollout.h), and a job is run only when CheckJob finds it within the actor's own
/// configuration (job_check.h): a job cannot ask for the oracle or an evaluation state.
///
/// Halting (issue 18 §3): an emergency stop (EstopListener, `evolve stop`) or the dead-man
/// timer (learner or coordinator silent for deadman_s) is checked before every simulator
/// step and while the critic is asked; the rollout in progress is abandoned there (never
/// sent, never trained on; counted in rollouts_halted), its job goes back to the front of
/// the queue, and no job runs until the stop is lifted. The stop's acknowledgement leaves
/// only once the motion has halted. One thread: every LCM handler runs inside Run().

#include <lcm/lcm-cpp.hpp>

#include <memory>

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "lcmtypes/time_shares.h"
#include "actor/frame_publisher.h"
#include "actor/job_check.h"
#include "actor/scored_rollout.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/sim_env.h"
#include "critic/critic_client.h"
#include "evolve/ack_t.hpp"
#include "evolve/chunk_t.hpp"
#include "evolve/job_t.hpp"
#include "evolve/learner_status_t.hpp"
#include "evolve/stage_t.hpp"
#include "lcmtypes/chunking.h"
#include "lcmtypes/dedup_window.h"
#include "lcmtypes/estop_listener.h"
#include "lcmtypes/heartbeat_publisher.h"
#include "lcmtypes/retransmit_queue.h"
#include "learner/vla_policy.h"

namespace evolve {

struct ActorNodeOptions {
  std::string run_id;
  std::string sender;          ///< this process's id
  int render_size = 128;       ///< camera resolution (a multiple of the policy's input)
  int chunk_bytes = 60000;
  double pace_bytes_per_s = 100e6;  ///< TttConfig::pace_mb_per_s (1 GbE)
  RetransmitOptions retransmit;
  double heartbeat_period_s = 0.5;
  double finish_timeout_s = 15;  ///< at the end: how long to wait for acks and the final weights
  /// What this actor agrees to run (its own configuration); other jobs are acknowledged,
  /// refused and counted (jobs_refused), never run.
  JobLimits limits;
  int done_checks = 1;  ///< TttConfig::done_checks
  bool commit_final = false;  ///< TttConfig::commit_final
  bool reward_peak = false;   ///< TttConfig::reward_peak
  bool peak_truncate = false; ///< TttConfig::peak_truncate
  int critic_image = 0;       ///< TttConfig::critic_image
  int greedy_members = 0;  ///< TttConfig::greedy_members: jobs of a lower member index act with the argmax
  int sample_window = 0;   ///< TttConfig::sample_window
  /// TttConfig::execution, per task index (empty: whole chunks for every task).
  std::vector<RolloutExecution> execution;
  bool safety_limits = false;  ///< TttConfig::safety_limits: clamp to the task's SafetyLimits, end unsafe rollouts
  /// TttConfig::deadman_s: once heard from, the learner or the coordinator silent for this
  /// long halts the actor (as an emergency stop does) until both are heard again; 0: off.
  double deadman_s = 0;
  double frames_hz = 0;  ///< TttConfig::frames_hz: camera frames published per second (frame_t), 0 none
  /// TttConfig::envs_per_actor: up to this many queued jobs of one task, whose weights it
  /// holds, run together in lockstep (LockstepRollouts: one batched policy forward and one
  /// critic request set per chunk boundary); the rollouts are the same whatever the count.
  int envs = 1;
};

class ActorNode {
 public:
  /// `lcm` must outlive the node and be handled by no other thread.
  ActorNode(lcm::LCM* lcm, ActorNodeOptions options);
  /// Serves until the coordinator declares the run done (then it delivers what is pending
  /// and fetches the final weights) or `stop()` returns true. Returns true when the run
  /// finished.
  bool Run(const std::function<bool()>& stop);

  int64_t weight_version() const { return version_; }
  int64_t weight_checksum() const { return checksum_; }
  long jobs_done() const { return jobs_done_; }
  /// Counters reported in heartbeats and the summary.
  std::map<std::string, double> Counters() const;

 private:
  struct Scene {
    std::unique_ptr<SimEnv> env;
    std::unique_ptr<SceneRenderer> renderer;
  };
  void Service(int timeout_ms);
  /// Handles every LCM message already waiting, without blocking.
  void DrainLcm();
  void OnJob(const job_t& msg);
  void OnAck(const ack_t& msg);
  void OnWeights(const chunk_t& msg);
  void OnStatus(const learner_status_t& msg);
  void OnStage(const stage_t& msg);
  void FetchWeights();
  bool AdoptNewestWeights();
  /// Runs `jobs` (one task, 1 to options.envs of them) in lockstep and sends each rollout.
  void RunJobs(const std::vector<job_t>& jobs);
  /// Sends one finished rollout to the learner (paced chunks, retransmitted until acknowledged).
  void SendRollout(const job_t& job, ScoredRollout& r);
  /// The jobs at the front of the queue that can run together now (its weights held):
  /// the first, and those right behind it of the same task and reward, up to options.envs.
  std::vector<job_t> TakeRunnableJobs();
  /// True while an emergency stop or the dead-man timer holds this actor.
  bool Halted();
  /// Starts or ends a dead-man halt from the time since the learner and the coordinator were heard.
  void UpdateDeadman();
  /// The heartbeat state: estop, deadman, busy or idle.
  const char* State();
  /// The scene of `task` for lockstep slot `slot` (each slot its own env and renderer).
  Scene& SceneFor(const std::string& suite, int task, int slot);

  lcm::LCM* lcm_;
  ActorNodeOptions options_;
  std::string ack_channel_, rollout_channel_, resend_channel_;
  HeartbeatPublisher heartbeat_;
  CriticClient critic_;
  RetransmitQueue retransmit_;
  ChunkAssembler weight_chunks_{4};
  DedupWindow<std::pair<std::string, int64_t>> seen_jobs_;  // (coordinator, dispatch seq)
  std::deque<job_t> jobs_;
  // (suite, task, slot): slot 0 of every task met, the other slots of the current task only.
  std::map<std::tuple<std::string, int, int>, Scene> scenes_;
  // Weights in use (adopted between rollouts) and the newest whole set received.
  std::unique_ptr<VlaPolicy> policy_;
  std::string architecture_;
  nn::Vec params_;
  int64_t version_ = -1, checksum_ = 0;
  std::vector<uint8_t> newest_bytes_;
  int64_t newest_version_ = -1, newest_checksum_ = 0;
  // The learner's announcement.
  std::string learner_;
  int64_t announced_version_ = -1, announced_checksum_ = 0;
  std::chrono::steady_clock::time_point last_weight_chunk_{}, last_fetch_{}, last_status_{};
  long foreign_sender_ = 0;
  double fetch_wait_s_ = 0.2;
  bool done_ = false;
  bool busy_ = false;
  int64_t next_seq_ = 1;
  long jobs_done_ = 0, jobs_duplicate_ = 0, jobs_refused_ = 0, rollouts_sent_ = 0, fetches_ = 0, weights_rejected_ = 0,
       foreign_ = 0, acks_unknown_ = 0;
  std::vector<std::shared_ptr<void>> subscriptions_;  // decoding ones, counting malformed messages
  long malformed_ = 0;
  long actions_clamped_ = 0, rollouts_unsafe_ = 0;  // safety limits (issue 18 §4)
  EstopListener estop_;
  FramePublisher frames_;
  std::chrono::steady_clock::time_point learner_heard_{}, coordinator_heard_{};  // epoch: not yet
  bool deadman_ = false;
  long rollouts_halted_ = 0, deadman_halts_ = 0;
  long lockstep_batches_ = 0, lockstep_max_ = 0;  // RunJobs calls, and the most jobs one ran together
  TimeShares times_;  // physics, render, policy, critic, lcm, weights, rollout_send; the rest waits
};

}  // namespace evolve
