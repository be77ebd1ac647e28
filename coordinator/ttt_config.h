#pragma once
/// @file
/// TttConfig: the one configuration of a distributed TTT run, shared by every process
/// (coordinator, learner, actors) and by `evolve ttt`, which writes it into the run
/// directory. The format is JSON; every key is optional and defaults to the value shown by
/// `--print-config`. Reading is strict: an unknown key, a value of the wrong type or one
/// out of range is an error naming the file, the key and what is accepted. Plain data.

#include <cstdint>
#include <string>
#include <vector>

#include "actor/rollout_execution.h"
#include "coordinator/horizon_schedule.h"

namespace evolve {

struct TttConfig {
  // The run.
  std::string suite = "object";
  std::vector<int> tasks;       ///< empty: every task of the suite
  int iterations = 16;          ///< TTT iterations: one group per task each
  int group = 8;                ///< G
  std::string reward = "interval";  ///< interval, interval-start-check, vanilla, uniform-K, binary, oracle
  double tau = 0.95;
  /// A rollout that reaches its horizon without passing tau is rewarded with the estimate of
  /// its last check instead of the value committed at its last milestone (the steps after
  /// the milestone count too).
  bool commit_final = false;
  /// A rollout is rewarded with the highest estimate of any of its checks instead of its
  /// last (the best state it reached, as an evaluation that ends at the first success
  /// counts it): the audit found 43-44% of spatial's and goal's successes undone by the
  /// end of their rollouts (the policy went on past the goal), against 9% on object.
  /// Binary rewards are unchanged. Off: the published figures.
  bool reward_peak = false;
  /// With reward_peak: a rollout rewarded with its peak is cut, in hindsight, at the check
  /// of the peak, as if it had ended as done there: the learner trains on (and the audit
  /// replays) only the chunks before that check, not the steps that undid the goal. Off:
  /// the published figures.
  bool peak_truncate = false;
  /// The first this many members of every group act with the argmax (the policy evaluation
  /// uses) instead of sampling; their tokens' log-probabilities are still taken at the
  /// temperature, so GRPO scores them as any member. 0: every member samples, as the
  /// published figures. At most group - 1 (a group needs a sampled member).
  int greedy_members = 0;
  /// Sampled members draw each token only from the bins within this many of its argmax
  /// (nn::Categorical::SampleWindow), so exploration varies the argmax's choice locally
  /// instead of jumping between the distant, nearly tied modes that the 1-demo policies'
  /// position tokens have (where GRPO's updates flip the argmax). GRPO still scores the
  /// tokens under the whole distribution at the temperature. 0: the whole distribution,
  /// the published figures.
  int sample_window = 0;
  /// How the policy acts, per task (as `evolve sft` chooses for evaluation): empty or
  /// {"off"}, the published figures, executes whole chunks; one entry applies to every
  /// task, else one per task of the suite, each "off" (whole chunks), "off/K" (K = 1, 2 or
  /// 4 of each chunk's 8 steps, then a new plan) or a number D in [-2, 2] (a plan at every
  /// step, temporal ensembling with decay D, as `evolve eval --ensemble D`). Whatever the
  /// execution, GRPO scores one sampled plan per 8 steps (RolloutOptions::record_offset),
  /// and the critic checks every 8 steps.
  std::vector<std::string> execution;
  /// What `execution` says for task `task`: steps executed per plan and, when ensembling,
  /// the decay. Throws for a malformed entry (Validate names it).
  using Execution = RolloutExecution;
  /// ExecutionFor every task of the suite, in task order (empty when every task runs whole
  /// chunks).
  std::vector<Execution> ExecutionPerTask() const;
  /// `execution` as evolve eval's --execution takes it, comma-separated; empty when every
  /// task runs whole chunks.
  std::string ExecutionWords() const;
  Execution ExecutionFor(int task) const;
  /// One entry of `execution` ("off", "off/1", "off/2", "off/4" or a decay in [-2, 2]);
  /// throws std::invalid_argument naming what is accepted.
  static Execution ParseExecution(const std::string& word);
  /// Actors clamp every action to the task's SafetyLimits and end a rollout that leaves the
  /// workspace or pushes a contact past the force limit as unsafe, rewarded 0 (issue 18
  /// §4). Off by default: at the task defaults it ended 14 of 24 (and 119 of 176) object
  /// TTT rollouts of the 1-demo policy, at 400-640 N, and its effect on the gain is not yet
  /// measured; the published figures were made without it.
  bool safety_limits = false;
  /// Consecutive checks above tau before a rollout ends as done (ProgressOptions::done_checks).
  int done_checks = 1;
  /// With several critic checkpoints (`evolve ttt --critic a,b,c`): how each critic worker
  /// makes their answers one (EnsembleRule: min, mean or mean-std) and the k of mean-std.
  /// One checkpoint, the default, is that critic alone whatever the rule.
  std::string critic_ensemble = "min";
  double critic_ensemble_k = 1.0;
  /// Size (px, square) of the frames the actors send the critic: the critic checkpoint's
  /// input size, which divides the 128 px camera frames (32, 64 or 128). 0: the policy's
  /// input size, as the published figures; `evolve ttt` and `ttt-local` set it from the
  /// critic they are given when that critic's differs.
  int critic_image = 0;
  /// 1.0, not the 1.6 of 7B VLAs: at 1.6 this small policy's samples succeed far less often
  /// than its argmax, and TTT from them degraded it (see README, measured figures).
  float temperature = 1.0f;
  uint64_t seed = 0;
  int refills = 2;              ///< dynamic sampling: new groups tried when all rewards are equal
  int max_horizon = 0;          ///< caps every task's max steps (0: the suite's own)
  HorizonSchedule horizon;
  // The learner.
  float lr = 3e-5f;
  int epochs = 1;               ///< Adam steps per group (per step's groups)
  /// Adam::Options::warmup_steps: the learning rate rises linearly over the run's first this
  /// many Adam steps (0: none, as the published figures).
  int lr_warmup_steps = 0;
  /// Groups whose loss one Adam step averages (in a synchronous run, in task order; 0: all
  /// of an iteration's used groups in one step). Asynchronous runs take 1 only.
  int groups_per_step = 1;
  /// GrpoOptions::gradient_surgery (PCGrad) across the groups of each step: a step over
  /// several tasks' groups removes from each group's gradient what conflicts with another
  /// group's (false: the plain mean, as the published figures). Needs groups_per_step != 1.
  bool gradient_surgery = false;
  /// Every this many iterations the learner (and ttt-local) also keeps the weights of that
  /// point as policy_iter_NNNN.ckpt (NNNN: iterations done), so one long run can be
  /// evaluated part way (0: policy_latest.ckpt only, as the published figures). Synchronous
  /// runs only: an asynchronous learner has no iteration boundary.
  int checkpoint_every = 0;
  /// GRPO advantages divide by max(std of the group's rewards, this) (0: plain GRPO).
  double advantage_std_floor = 0.0;
  /// GrpoOptions::positive_only: negative advantages taken as 0 (false: plain GRPO, as the
  /// published figures).
  bool advantage_positive_only = false;
  /// Weight of the GRPO loss's KL penalty to the SFT policy the run started from (grpo.h;
  /// 0: none, as in the paper).
  double kl_beta = 0.0;
  /// Weight of the demonstration anchor (learner/demo_anchor.h; 0: none, as the published
  /// figures): every GRPO step also descends demo_loss x the SFT cross-entropy on a batch of
  /// demo_batch frames of the demonstrations in demo_data (the first demo_per_task of each
  /// task, 0: all; at most demo_frames of their frames, evenly strided). `evolve ttt` writes
  /// those frames to RUN/demo_anchor.bin, which the learner reads.
  double demo_loss = 0.0;
  std::string demo_data;
  int demo_per_task = 1;
  int demo_frames = 2048;
  int demo_batch = 64;
  /// Trust region of each GRPO step (GrpoOptions::max_kl; 0: none, as the published figures):
  /// the mean KL from the policy before the step to the one after it, over the sampled tokens
  /// of every group of the update (in a synchronous run, of the whole iteration, so that a
  /// step for one task is held on the other tasks' states too), may be at most this; a step
  /// past it is halved back, or undone.
  double trust_region_kl = 0.0;
  /// Test-time training moves the action head only: the vision-language encoder keeps its
  /// SFT weights (GrpoOptions::frozen_params); false: every parameter trains, as in the paper.
  bool freeze_encoder = false;
  /// Threads of the learner's GRPO update (GrpoOptions::threads); 1, the default, is what
  /// the published figures used (another count changes the weights in the last bits).
  int update_threads = 1;
  float clip_norm = 1.0f;
  int max_staleness = 8;        ///< rollouts more versions old than this are rejected (and reissued; asynchronous runs)
  /// Synchronous GRPO: every rollout of iteration i is sampled with the weights at the end
  /// of iteration i-1, and the learner applies the iteration's groups together, in task
  /// order, once all of its slots are resolved. The run is then a function of its seeds
  /// alone, whatever the load, the number of actors or critic workers. false: the
  /// asynchronous pipeline (the next iteration starts while the last groups finish, updates
  /// in arrival order, rollouts up to max_staleness versions old).
  bool synchronous = true;
  /// The tasks a run's iterations have slots for, in slot order (`tasks`, or every task of
  /// the suite).
  std::vector<int> SlotTasks() const;
  // The coordinator.
  double actor_timeout_s = 3.0;  ///< an actor unheard of for this long is dead; its jobs go to others
  /// The actors' dead-man timer: an actor that has not heard the learner or the
  /// coordinator for this long halts (abandons its rollout, runs no job) until both are
  /// heard again (issue 18 §3); 0 turns it off.
  double deadman_s = 10.0;
  /// Camera frames each actor publishes per second for watching (frame_t on
  /// EVOLVE_<RUN>_FRAME, shown by `evolve monitor --http` and lcm-spy); 0: none.
  double frames_hz = 0;
  double job_timeout_s = 60.0;   ///< a job unfinished for this long is issued again
  int jobs_per_actor = 2;        ///< jobs an actor holds at once (one running, the rest queued)
  /// Environments an actor steps in lockstep (LockstepRollouts, issue 15 §3): up to this many
  /// of its jobs of one task run together, with one batched policy forward and one critic
  /// request set per chunk boundary. The coordinator then lets an actor hold
  /// jobs_per_actor + envs_per_actor - 1 jobs. The rollouts, and so a synchronous run's
  /// weights, are the same bit for bit whatever the count; 1, the default, is one at a time.
  int envs_per_actor = 1;
  /// The most jobs the coordinator lets one actor hold.
  int JobsHeldPerActor() const { return jobs_per_actor + envs_per_actor - 1; }
  // Delivery and liveness.
  int chunk_bytes = 60000;
  /// Megabytes per second per large payload (weights, rollouts). 100 suits a 1 GbE link (125 MB/s
  /// raw) with room for the other traffic; on 10 GbE set 1000.
  double pace_mb_per_s = 100;
  double retransmit_first_s = 0.5;
  double retransmit_max_s = 4.0;
  double heartbeat_period_s = 0.5;
  double status_period_s = 0.25;  ///< learner status and coordinator stage republishing

  /// Reads a JSON file over the defaults. Throws std::invalid_argument naming `path`, the
  /// key and what it accepts.
  static TttConfig FromFile(const std::string& path);
  /// Reads JSON text over `base`; `where` names the source in errors.
  static TttConfig FromJson(const std::string& text, const std::string& where, TttConfig base);
  /// Every key with its value, documented order.
  std::string ToJson() const;
  /// Checks ranges and names (suite, reward, horizon fractions); throws std::invalid_argument.
  void Validate() const;
};

}  // namespace evolve
