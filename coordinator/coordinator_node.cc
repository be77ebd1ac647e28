#include "coordinator/coordinator_node.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "learner/nn/atomic_file.h"
#include "evolve/stage_t.hpp"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/typed_subscription.h"

namespace evolve {
namespace {
double Since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

CoordinatorNode::CoordinatorNode(lcm::LCM* lcm, CoordinatorNodeOptions options)
    : lcm_(lcm),
      options_(std::move(options)),
      config_(options_.config),
      job_channel_(RunChannel(options_.run_id, "JOB")),
      stage_channel_(RunChannel(options_.run_id, "STAGE")),
      heartbeat_(lcm, options_.run_id, "coordinator", options_.sender, options_.config.heartbeat_period_s),
      retransmit_({options_.config.retransmit_first_s, 2.0, options_.config.retransmit_max_s}),
      plan_(config_, options_.run_id, options_.sender),
      state_(options_.out_dir) {
  plan_.set_on_cancel([this](int64_t seq) { retransmit_.Drop(seq); });
  estop_ = std::make_unique<EstopListener>(lcm_, options_.run_id, options_.sender, &malformed_, &foreign_);
  subscriptions_.push_back(std::make_shared<TypedSubscription<ack_t>>(
      lcm_, RunChannel(options_.run_id, "ACK"), [this](const ack_t& m) { OnAck(m); }, &malformed_, RunScope{options_.run_id, &foreign_}));
  subscriptions_.push_back(std::make_shared<TypedSubscription<heartbeat_t>>(
      lcm_, RunChannel(options_.run_id, "HEARTBEAT"), [this](const heartbeat_t& m) { OnHeartbeat(m); }, &malformed_, RunScope{options_.run_id, &foreign_}));
  subscriptions_.push_back(std::make_shared<TypedSubscription<learner_status_t>>(
      lcm_, RunChannel(options_.run_id, "STATUS"), [this](const learner_status_t& m) { OnStatus(m); }, &malformed_,
      RunScope{options_.run_id, &foreign_}, "learner"));
}

std::map<std::string, double> CoordinatorNode::Counters() const {
  return {{"iteration", double(plan_.iteration())},
          {"jobs_issued", double(plan_.jobs_issued())},
          {"jobs_reissued", double(plan_.jobs_reissued())},
          {"jobs_queued", double(plan_.queued())},
          {"actors_live", double(plan_.actors_live())},
          {"actors_lost", double(plan_.actors_lost())},
          {"groups_used", double(plan_.groups_used())},
          {"groups_dropped", double(plan_.groups_dropped())},
          {"retransmissions", double(retransmit_.retransmissions())},
          {"state_writes", double(state_.writes())},
          {"write_failures", double(write_failures_)},
          {"dropped_foreign_run", double(foreign_)},
          {"dropped_malformed", double(malformed_)},
          {"dropped_unauthenticated", double(MessageAuth::rejected())},
          {"dropped_replay", double(MessageAuth::replays())},
          {"dropped_forged_role", double(MessageAuth::forged_role())},
          {"dropped_foreign_sender", double(plan_.foreign_sender())}};
}

void CoordinatorNode::OnAck(const ack_t& m) {
  if (m.target != options_.sender) return;
  retransmit_.Ack(m.seq);
}

void CoordinatorNode::OnHeartbeat(const heartbeat_t& m) {
  if (m.role == "actor") plan_.ActorHeard(m.sender, m.state == "stopping", PlanNow());
}

void CoordinatorNode::OnStatus(const learner_status_t& s) {
  if (plan_.LearnerStatus(s, PlanNow()) && s.num_done > 0) SaveState();
}

CoordinatorNode::Clock::time_point CoordinatorNode::PlanNow() {
  const auto now = Clock::now();
  if (estop_->stopped() != paused_) {
    paused_ = estop_->stopped();
    if (paused_) pause_start_ = now;
    else paused_total_ += now - pause_start_;
  }
  return (paused_ ? pause_start_ : now) - paused_total_;
}

void CoordinatorNode::SaveState() {
  std::string error;
  if (!state_.Save(plan_, &error)) {
    std::fprintf(stderr, "%s: coordinator state not written: %s\n", options_.sender.c_str(), error.c_str());
    ++write_failures_;
  }
}

bool CoordinatorNode::Resume(std::string* error) {
  if (!state_.Load(&plan_, error)) return false;
  resumed_ = true;
  return true;
}

void CoordinatorNode::PublishStage(bool done) {
  stage_t s{};
  s.utime = NowMicros();
  s.run_id = options_.run_id;
  s.iteration = plan_.iteration();
  if (s.iteration != stage_iteration_) {
    stage_iteration_ = s.iteration;
    stage_iteration_utime_ = s.utime;
  }
  s.iteration_utime = stage_iteration_utime_;
  // After the last iteration, the stage of the last one.
  const int shown = std::min(plan_.iteration(), config_.iterations - 1);
  s.stage = plan_.StageOf(shown);
  s.horizon = plan_.MaxHorizonOf(shown);
  s.weight_version = plan_.learner_version();
  s.done = done;
  PublishSigned(lcm_, stage_channel_, s);
  last_stage_ = Clock::now();
}

void CoordinatorNode::WriteRunState(bool done) {
  if (options_.out_dir.empty()) return;
  nlohmann::json j = {{"run_id", options_.run_id},
                      {"done", done},
                      {"iterations", config_.iterations},
                      {"iterations_done", done ? config_.iterations : plan_.iteration()},
                      {"weight_version", plan_.learner_version()},
                      {"groups", plan_.num_groups()},
                      {"groups_unfinished", plan_.groups_unfinished()},
                      {"groups_used", plan_.groups_used()},
                      {"groups_dropped", plan_.groups_dropped()},
                      {"jobs", plan_.num_jobs()},
                      {"jobs_issued", plan_.jobs_issued()},
                      {"jobs_reissued", plan_.jobs_reissued()},
                      {"actors_seen", plan_.actors_seen()},
                      {"actors_lost", plan_.actors_lost()}};
  std::string error;
  if (!nn::AtomicWriteFile(options_.out_dir + "/run_state.json", j.dump(2) + "\n", &error)) {
    std::fprintf(stderr, "%s: run state not written: %s\n", options_.sender.c_str(), error.c_str());
    ++write_failures_;
  }
}

bool CoordinatorNode::Run(const std::function<bool()>& stop,
                          const std::function<void(const CoordinatorIteration&)>& report) {
  if (!options_.out_dir.empty()) {
    metrics_.open(options_.out_dir + "/metrics.jsonl", resumed_ ? std::ios::app : std::ios::trunc);
    if (!metrics_) throw std::runtime_error("cannot write " + options_.out_dir + "/metrics.jsonl");
  }
  if (!resumed_) plan_.MaybeStartIteration(PlanNow());
  SaveState();
  PublishStage(false);
  while (!stop()) {
    lcm_->handleTimeout(10);
    const auto now = PlanNow();
    plan_.CheckLiveness(now);
    if (!paused_) {  // stopped: nothing new starts or goes out
      if (plan_.MaybeStartIteration(now)) SaveState();
      for (const job_t& msg : plan_.Dispatch(now, NowMicros()))
        retransmit_.Add(msg.seq, [this, msg] { PublishSigned(lcm_, job_channel_, msg); });
    }
    retransmit_.Poll();
    heartbeat_.Maybe(paused_ ? "paused" : "busy", plan_.learner_version(), 0.0f, Counters());
    if (Since(last_stage_) >= config_.status_period_s) PublishStage(false);
    const std::optional<CoordinatorIteration> done = plan_.TakeFinishedIteration(PlanNow());
    if (!done) continue;
    const CoordinatorIteration& m = *done;
    if (metrics_.is_open()) {
      nlohmann::json line = {{"iteration", m.iteration},   {"stage", m.stage},
                             {"horizon", m.horizon},       {"weight_version", m.weight_version},
                             {"mean_reward", m.mean_reward}, {"critic_calls", m.critic_calls},
                             {"rollouts", m.rollouts},     {"groups_used", m.groups_used},
                             {"groups_dropped", m.groups_dropped}, {"jobs_reissued", m.jobs_reissued},
                             {"seconds", m.seconds}, {"elapsed_s", Since(plan_.first_dispatch())}};
      metrics_ << line.dump() << "\n" << std::flush;
    }
    if (report) report(m);
    SaveState();
    WriteRunState(false);
    if (plan_.finished()) {
      WriteRunState(true);
      const auto end = Clock::now();
      // Announce the end for a while, ten times a second (handleTimeout returns at every
      // datagram, this process's own included, so the pace is kept by the clock).
      auto next = Clock::now();
      while (Since(end) < options_.done_publish_s && !stop()) {
        if (Clock::now() >= next) {
          PublishStage(true);
          heartbeat_.Maybe("stopping", plan_.learner_version(), 0.0f, Counters(), true);
          next = Clock::now() + std::chrono::milliseconds(100);
        }
        lcm_->handleTimeout(20);
      }
      return true;
    }
    PublishStage(false);
  }
  WriteRunState(false);
  return false;
}

}  // namespace evolve
