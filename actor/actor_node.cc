#include "actor/actor_node.h"

#include <optional>

#include <stdexcept>
#include <thread>

#include "actor/sim/goal_oracle.h"
#include "actor/lockstep_rollouts.h"
#include "actor/sim/suites.h"
#include "evolve/resend_t.hpp"
#include "evolve/rollout_t.hpp"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/typed_subscription.h"
#include "learner/rollout_codec.h"
#include "learner/weights_payload.h"

namespace evolve {
namespace {
using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
constexpr double kLearnerSilentS = 5.0;
}  // namespace

ActorNode::ActorNode(lcm::LCM* lcm, ActorNodeOptions options)
    : lcm_(lcm),
      options_(std::move(options)),
      ack_channel_(RunChannel(options_.run_id, "ACK")),
      rollout_channel_(RunChannel(options_.run_id, "ROLLOUT")),
      resend_channel_(RunChannel(options_.run_id, "RESEND")),
      heartbeat_(lcm, options_.run_id, "actor", options_.sender, options_.heartbeat_period_s),
      critic_(lcm, options_.run_id, options_.sender),
      retransmit_(options_.retransmit),
      estop_(lcm, options_.run_id, options_.sender, &malformed_, &foreign_),
      frames_(lcm, options_.run_id, options_.sender, options_.frames_hz) {
  critic_.set_interrupt([this] { return Halted(); }, "the actor is halted");
  subscriptions_.push_back(std::make_shared<TypedSubscription<job_t>>(
      lcm_, RunChannel(options_.run_id, "JOB"), [this](const job_t& m) { OnJob(m); }, &malformed_, RunScope{options_.run_id, &foreign_}, "coordinator"));
  subscriptions_.push_back(std::make_shared<TypedSubscription<ack_t>>(
      lcm_, ack_channel_, [this](const ack_t& m) { OnAck(m); }, &malformed_, RunScope{options_.run_id, &foreign_}));
  subscriptions_.push_back(std::make_shared<TypedSubscription<chunk_t>>(
      lcm_, RunChannel(options_.run_id, "WEIGHTS"), [this](const chunk_t& m) { OnWeights(m); }, &malformed_, RunScope{options_.run_id, &foreign_}, "learner"));
  subscriptions_.push_back(std::make_shared<TypedSubscription<learner_status_t>>(
      lcm_, RunChannel(options_.run_id, "STATUS"), [this](const learner_status_t& m) { OnStatus(m); }, &malformed_, RunScope{options_.run_id, &foreign_}, "learner"));
  subscriptions_.push_back(std::make_shared<TypedSubscription<stage_t>>(
      lcm_, RunChannel(options_.run_id, "STAGE"), [this](const stage_t& m) { OnStage(m); }, &malformed_, RunScope{options_.run_id, &foreign_}, "coordinator"));
}

std::map<std::string, double> ActorNode::Counters() const {
  std::map<std::string, double> c = {{"jobs_done", double(jobs_done_)},
          {"actions_clamped", double(actions_clamped_)},
          {"rollouts_unsafe", double(rollouts_unsafe_)},
          {"rollouts_halted", double(rollouts_halted_)},
          {"estop_changes", double(estop_.changes())},
          {"deadman_halts", double(deadman_halts_)},
          {"frames_published", double(frames_.published())},
          {"jobs_queued", double(jobs_.size())},
          {"jobs_duplicate", double(jobs_duplicate_)},
          {"jobs_refused", double(jobs_refused_)},
          {"rollouts_sent", double(rollouts_sent_)},
          {"rollouts_unacked", double(retransmit_.pending())},
          {"retransmissions", double(retransmit_.retransmissions())},
          {"weight_fetches", double(fetches_)},
          {"weights_rejected", double(weights_rejected_ + weight_chunks_.rejected())},
          {"critic_resends", double(critic_.resends())},
          {"dropped_foreign_run", double(foreign_)},
          {"dropped_malformed", double(malformed_)},
          {"dropped_unauthenticated", double(MessageAuth::rejected())},
          {"dropped_replay", double(MessageAuth::replays())},
          {"dropped_forged_role", double(MessageAuth::forged_role())},
          {"dropped_foreign_sender", double(foreign_sender_)},
          {"oracle_calls", double(OracleCalls())},
          {"lockstep_batches", double(lockstep_batches_)},
          {"lockstep_max", double(lockstep_max_)}};
  times_.AddCounters(&c);
  return c;
}

void ActorNode::OnJob(const job_t& m) {
  coordinator_heard_ = Clock::now();  // a job for anyone says the coordinator is there
  if (m.target != options_.sender) return;
  // Every copy is acknowledged: the first ack may be lost.
  PublishAck(lcm_, ack_channel_, options_.run_id, options_.sender, m.sender, m.seq);
  // A retransmission of one dispatch carries its sequence number; a job issued again (its
  // first rollout was lost, rejected, or died with a learner) carries a new one and runs again.
  if (!seen_jobs_.Insert({m.sender, m.seq})) {
    ++jobs_duplicate_;
    return;
  }
  const std::string refusal = CheckJob(m, options_.limits);
  if (!refusal.empty()) {
    ++jobs_refused_;
    std::fprintf(stderr, "%s: job %lld refused: %s\n", options_.sender.c_str(), static_cast<long long>(m.job_id),
                 refusal.c_str());
    return;
  }
  jobs_.push_back(m);
}

void ActorNode::OnAck(const ack_t& m) {
  if (m.target != options_.sender) return;
  if (!retransmit_.Ack(m.seq)) ++acks_unknown_;
}

void ActorNode::OnWeights(const chunk_t& m) {
  if (m.kind != "weights" || m.object_id <= newest_version_) return;
  if (!learner_.empty() && m.sender != learner_) {
    ++foreign_sender_;  // only the learner this actor follows may send it weights
    return;
  }
  last_weight_chunk_ = learner_heard_ = Clock::now();
  std::vector<uint8_t> bytes;
  if (weight_chunks_.Add(m, &bytes) != ChunkAssembler::Result::kComplete) return;
  newest_bytes_ = std::move(bytes);
  newest_version_ = m.object_id;
  newest_checksum_ = m.checksum;
  learner_ = m.sender;
  weight_chunks_.ForgetOlder(m.sender, "weights", newest_version_ + 1);
  fetch_wait_s_ = 0.2;
}

void ActorNode::OnStatus(const learner_status_t& m) {
  // Follow one learner; another sender is taken only when that one has been silent for
  // a while (a restarted learner), never alongside it.
  if (!learner_.empty() && m.sender != learner_ && SecondsSince(last_status_) < kLearnerSilentS) {
    ++foreign_sender_;
    return;
  }
  if (m.sender != learner_) {
    learner_ = m.sender;
    announced_version_ = -1;
  }
  last_status_ = learner_heard_ = Clock::now();
  if (m.weight_version >= announced_version_) {
    announced_version_ = m.weight_version;
    announced_checksum_ = m.weight_checksum;
  }
}

void ActorNode::OnStage(const stage_t& m) {
  coordinator_heard_ = Clock::now();
  if (m.done) {
    done_ = true;
    // The coordinator's end carries the final version: the learner's last status may come
    // later than the end (a reordering network), and the actor must not leave on an older one.
    announced_version_ = std::max(announced_version_, m.weight_version);
  }
}

void ActorNode::FetchWeights() {
  // The learner announced weights this actor does not hold whole: after a quiet spell (the
  // broadcast may still be arriving) ask for what is missing, backing off.
  if (announced_version_ <= newest_version_ || learner_.empty()) return;
  if (SecondsSince(last_weight_chunk_) < 0.1 || SecondsSince(last_fetch_) < fetch_wait_s_) return;
  resend_t r{};
  r.utime = NowMicros();
  r.run_id = options_.run_id;
  r.sender = options_.sender;
  r.target = learner_;
  r.kind = "weights";
  r.object_id = announced_version_;
  r.missing = weight_chunks_.Missing(learner_, "weights", announced_version_);
  r.num_missing = static_cast<int32_t>(r.missing.size());
  PublishSigned(lcm_, resend_channel_, r);
  ++fetches_;
  last_fetch_ = Clock::now();
  fetch_wait_s_ = std::min(2.0, fetch_wait_s_ * 1.5);
}

bool ActorNode::AdoptNewestWeights() {
  if (newest_version_ <= version_) return version_ >= 0;
  auto t = times_.Measure("weights");
  std::string arch, error;
  nn::Vec params;
  if (!DecodeWeights(newest_bytes_, &arch, &params, &error)) {
    ++weights_rejected_;
    std::fprintf(stderr, "%s: weights version %lld rejected: %s\n", options_.sender.c_str(),
                 static_cast<long long>(newest_version_), error.c_str());
    newest_version_ = version_;
    return version_ >= 0;
  }
  if (!policy_ || arch != architecture_) {
    auto policy = std::make_unique<VlaPolicy>(VlaPolicy::ConfigFromArchitecture(arch));
    if (policy->architecture() != arch || policy->num_params() != params.size()) {
      ++weights_rejected_;
      newest_version_ = version_;
      return version_ >= 0;
    }
    policy_ = std::move(policy);
    architecture_ = arch;
  }
  if (params.size() != policy_->num_params()) {
    ++weights_rejected_;
    newest_version_ = version_;
    return version_ >= 0;
  }
  params_ = std::move(params);
  version_ = newest_version_;
  checksum_ = newest_checksum_;
  return true;
}

void ActorNode::DrainLcm() {
  while (lcm_->handleTimeout(0) > 0) {
  }
}

void ActorNode::Service(int timeout_ms) {
  // Handle everything that is waiting, then at most one blocking wait.
  DrainLcm();
  if (timeout_ms > 0) lcm_->handleTimeout(timeout_ms);
  retransmit_.Poll();
  FetchWeights();
  UpdateDeadman();
  heartbeat_.Maybe(State(), version_, busy_ ? 1.0f : 0.0f, Counters());
}

void ActorNode::UpdateDeadman() {
  if (options_.deadman_s <= 0 || done_) {
    deadman_ = false;
    return;
  }
  auto silent = [&](Clock::time_point t) { return t != Clock::time_point{} && SecondsSince(t) > options_.deadman_s; };
  const bool learner = silent(learner_heard_), coordinator = silent(coordinator_heard_);
  const bool expired = learner || coordinator;
  if (expired && !deadman_) {
    ++deadman_halts_;
    std::fprintf(stderr, "%s: dead-man: no word from the %s for %.1f s; halted until it is heard again\n",
                 options_.sender.c_str(), learner && coordinator ? "learner and the coordinator" : learner ? "learner" : "coordinator",
                 options_.deadman_s);
  } else if (!expired && deadman_) {
    std::fprintf(stderr, "%s: dead-man: the learner and the coordinator are heard again; going on\n", options_.sender.c_str());
  }
  if (expired != deadman_) {
    deadman_ = expired;
    heartbeat_.Maybe(State(), version_, 0.0f, Counters(), true);
  }
}

bool ActorNode::Halted() {
  UpdateDeadman();
  return estop_.stopped() || deadman_;
}

const char* ActorNode::State() {
  if (estop_.stopped()) return "estop";
  if (deadman_) return "deadman";
  return busy_ ? "busy" : "idle";
}

ActorNode::Scene& ActorNode::SceneFor(const std::string& suite, int task, int slot) {
  auto key = std::make_tuple(suite, task, slot);
  auto it = scenes_.find(key);
  if (it != scenes_.end()) return it->second;
  const TaskSpec& spec = FindTask(suite, task);
  std::string error;
  Scene s;
  s.env = SimEnv::Create(spec, &error, options_.render_size);
  if (!s.env) throw std::runtime_error(error);
  s.renderer = SceneRenderer::Create(s.env->model(), options_.render_size, &error);
  if (!s.renderer) throw std::runtime_error(error);
  return scenes_.emplace(key, std::move(s)).first->second;
}

std::vector<job_t> ActorNode::TakeRunnableJobs() {
  std::vector<job_t> jobs;
  while (!jobs_.empty() && static_cast<int>(jobs.size()) < options_.envs) {
    const job_t& j = jobs_.front();
    if (version_ < j.weight_version) break;  // wait for the weights the job asks for
    if (!jobs.empty() && (j.suite != jobs[0].suite || j.task != jobs[0].task || j.reward_mode != jobs[0].reward_mode)) break;
    jobs.push_back(j);
    jobs_.pop_front();
  }
  return jobs;
}

void ActorNode::RunJobs(const std::vector<job_t>& jobs) {
  busy_ = true;
  heartbeat_.Maybe("busy", version_, 1.0f, Counters(), true);
  ++lockstep_batches_;
  lockstep_max_ = std::max<long>(lockstep_max_, static_cast<long>(jobs.size()));
  // Every task keeps its first scene; the lockstep slots beyond it are kept for this task
  // only, so an actor holds at most (tasks + envs - 1) scenes, not tasks x envs.
  for (auto it = scenes_.begin(); it != scenes_.end();) {
    const auto& [suite, task, slot] = it->first;
    if (slot > 0 && (suite != jobs[0].suite || task != jobs[0].task)) {
      it = scenes_.erase(it);
    } else {
      ++it;
    }
  }
  std::vector<LockstepMember> members;
  for (size_t i = 0; i < jobs.size(); ++i) {
    const job_t& job = jobs[i];
    Scene& scene = SceneFor(job.suite, job.task, static_cast<int>(i));
    scene.env->Reset(static_cast<uint64_t>(job.init_seed));
    LockstepMember m;
    m.env = scene.env.get();
    m.renderer = scene.renderer.get();
    ScoredRolloutOptions& ro = m.options;
    ro.horizon = job.horizon;
    ro.temperature = job.temperature;
    ro.seed = static_cast<uint64_t>(job.rollout_seed);
    ro.reward = job.reward_mode;
    ro.tau = job.tau;
    ro.done_checks = options_.done_checks;
    ro.commit_final = options_.commit_final;
    ro.reward_peak = options_.reward_peak;
    ro.peak_truncate = options_.peak_truncate;
    ro.critic_image = options_.critic_image;
    ro.greedy = job.member < options_.greedy_members;
    ro.sample_window = options_.sample_window;
    if (job.task >= 0 && job.task < static_cast<int>(options_.execution.size()))
      ro.execution = options_.execution[job.task];
    ro.times = &times_;
    ro.limits = options_.safety_limits ? &scene.env->task().limits : nullptr;
    if (options_.frames_hz > 0)
      ro.on_frame = [this, &job](int step, const uint8_t* rgb, int size, double progress) {
        frames_.Maybe(job.suite, job.task, job.job_id, step, rgb, size, progress);
      };
    ro.halt = [this] {
      DrainLcm();  // a stop that arrived during the last step
      return Halted();
    };
    members.push_back(std::move(m));
  }
  const std::string instruction = members[0].env->task().instruction;
  // One request set for every member's pairs; the first job's id keeps them on one worker
  // for the batch's life, where its milestones stay encoded.
  CriticFn critic = [&](const std::vector<std::pair<const uint8_t*, const uint8_t*>>& pairs, int image) {
    std::vector<CriticClient::Pair> p;
    for (const auto& [a, b] : pairs) p.push_back({a, b});
    return critic_.Score(p, image, instruction, jobs[0].job_id);
  };
  std::vector<ScoredRollout> results;
  try {
    results = RunLockstepRollouts(*policy_, params_.data(), members,
                                  jobs[0].reward_mode == "oracle" ? CriticFn() : critic, [&] { Service(0); });
  } catch (const ScoreInterrupted&) {
    results.assign(jobs.size(), ScoredRollout());  // halted while the critic was asked: nothing moved meanwhile
    for (ScoredRollout& r : results) r.result.halted = true;
  }
  // Abandoned where they stood: never sent, never trained on. Their jobs run again, from
  // their start, once the stop is lifted (the same seeds and weights: the same rollouts),
  // in their order at the front of the queue.
  for (size_t i = jobs.size(); i-- > 0;) {
    if (!results[i].result.halted) continue;
    ++rollouts_halted_;
    std::fprintf(stderr, "%s: job %lld abandoned at step %d: %s\n", options_.sender.c_str(),
                 static_cast<long long>(jobs[i].job_id), results[i].result.steps,
                 estop_.stopped() ? "emergency stop" : "dead-man timer");
    jobs_.push_front(jobs[i]);
  }
  for (size_t i = 0; i < jobs.size(); ++i)
    if (!results[i].result.halted) SendRollout(jobs[i], results[i]);
  busy_ = false;
  heartbeat_.Maybe(State(), version_, 0.0f, Counters(), true);
}

void ActorNode::SendRollout(const job_t& job, ScoredRollout& r) {
  auto send_time = std::make_optional<TimeShares::Scope>(&times_, "rollout_send");
  rollout_t m{};
  m.utime = NowMicros();
  m.run_id = options_.run_id;
  m.sender = options_.sender;
  m.job_id = job.job_id;
  m.group_id = job.group_id;
  m.group_size = job.group_size;
  m.member = job.member;
  m.suite = job.suite;
  m.task = job.task;
  m.init_seed = job.init_seed;
  m.weight_version = version_;
  m.iteration = job.iteration;
  m.attempt = job.attempt;
  m.temperature = job.temperature;
  m.reward = r.reward;
  m.reward_mode = job.reward_mode;
  m.critic_calls = r.critic_calls;
  m.clamped_actions = options_.safety_limits ? r.result.clamped_actions : -1;  // -1: no limits (the audit replays none)
  m.unsafe = r.result.unsafe;
  if (r.result.unsafe) {
    ++rollouts_unsafe_;
    std::fprintf(stderr, "%s: job %lld ended unsafe at step %d: %s\n", options_.sender.c_str(),
                 static_cast<long long>(job.job_id), r.result.steps, r.result.unsafe_reason.c_str());
  }
  actions_clamped_ += r.result.clamped_actions;
  EncodeRolloutChunks(r.result, policy_->config().image, options_.render_size, &m);
  std::vector<uint8_t> bytes(m.getEncodedSize());
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const int64_t seq = next_seq_++;
  auto chunks = std::make_shared<std::vector<chunk_t>>(
      SplitIntoChunks({options_.run_id, options_.sender, seq, "rollout", job.job_id}, bytes, options_.chunk_bytes));
  send_time.reset();  // Add sends at once, under its own scope
  retransmit_.Add(seq, [this, chunks] {
    auto t = times_.Measure("rollout_send");
    PublishChunks(lcm_, rollout_channel_, *chunks, {}, options_.pace_bytes_per_s);
  });
  ++rollouts_sent_;
  ++jobs_done_;
}

bool ActorNode::Run(const std::function<bool()>& stop) {
  heartbeat_.Maybe("starting", version_, 0.0f, Counters(), true);
  while (!stop()) {
    Service(jobs_.empty() || Halted() ? 20 : 0);
    if (done_) break;
    if (jobs_.empty() || Halted()) continue;
    AdoptNewestWeights();
    const std::vector<job_t> batch = TakeRunnableJobs();
    if (batch.empty()) continue;  // waiting for the weights the first job asks for
    estop_.HoldAcks(true);  // a stop is acknowledged once these rollouts have halted
    try {
      RunJobs(batch);
      estop_.HoldAcks(false);
    } catch (const std::runtime_error& e) {
      // No critic answered (the pool is restarting, the network is down): keep the jobs,
      // wait, try again; the coordinator reissues them elsewhere if this takes too long.
      for (const job_t& j : batch)
        std::fprintf(stderr, "%s: job %lld put back: %s\n", options_.sender.c_str(), static_cast<long long>(j.job_id),
                     e.what());
      busy_ = false;
      estop_.HoldAcks(false);
      jobs_.insert(jobs_.begin(), batch.begin(), batch.end());
      const auto until = Clock::now() + std::chrono::seconds(1);
      while (Clock::now() < until && !stop()) Service(20);
    }
  }
  if (!done_) return false;
  // The run is over: deliver what is unacknowledged and hold the final weights.
  const auto start = Clock::now();
  while (!stop() && SecondsSince(start) < options_.finish_timeout_s) {
    AdoptNewestWeights();
    // (An actor that joined at the very end waits to hear the learner's final version.)
    if (retransmit_.pending() == 0 && announced_version_ >= 0 && version_ >= announced_version_) break;
    Service(20);
  }
  heartbeat_.Maybe("stopping", version_, 0.0f, Counters(), true);
  return true;
}

}  // namespace evolve
