#include "coordinator/coordinator_node.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "actor/init_states.h"
#include "actor/suites.h"
#include "evolve/stage_t.hpp"
#include "lcmtypes/lcm_names.h"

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
      retransmit_({options_.config.retransmit_first_s, 2.0, options_.config.retransmit_max_s}) {
  config_.Validate();
  tasks_ = config_.tasks;
  if (tasks_.empty())
    for (size_t t = 0; t < FindSuite(config_.suite).tasks.size(); ++t) tasks_.push_back(static_cast<int>(t));
  lcm_->subscribe(RunChannel(options_.run_id, "ACK"), &CoordinatorNode::OnAck, this);
  lcm_->subscribe(RunChannel(options_.run_id, "HEARTBEAT"), &CoordinatorNode::OnHeartbeat, this);
  lcm_->subscribe(RunChannel(options_.run_id, "STATUS"), &CoordinatorNode::OnStatus, this);
  if (!options_.out_dir.empty()) {
    metrics_.open(options_.out_dir + "/metrics.jsonl", std::ios::trunc);
    if (!metrics_) throw std::runtime_error("cannot write " + options_.out_dir + "/metrics.jsonl");
  }
}

std::map<std::string, double> CoordinatorNode::Counters() const {
  long live = 0;
  for (const auto& [id, a] : actors_) live += a.alive;
  return {{"iteration", double(iteration_)},     {"jobs_issued", double(jobs_issued_)},
          {"jobs_reissued", double(jobs_reissued_)}, {"jobs_queued", double(queue_.size())},
          {"actors_live", double(live)},          {"actors_lost", double(actors_lost_)},
          {"groups_used", double(groups_used_)},  {"groups_dropped", double(groups_dropped_)},
          {"retransmissions", double(retransmit_.retransmissions())},
          {"dropped_foreign_run", double(foreign_)}};
}

int CoordinatorNode::HorizonOf(int task, int iteration) const {
  int max_steps = FindTask(config_.suite, task).max_steps;
  if (config_.max_horizon > 0) max_steps = std::min(max_steps, config_.max_horizon);
  return config_.horizon.Horizon(iteration, max_steps);
}

void CoordinatorNode::OnAck(const lcm::ReceiveBuffer*, const std::string&, const ack_t* m) {
  if (m->run_id != options_.run_id || m->target != options_.sender) return;
  retransmit_.Ack(m->seq);
}

void CoordinatorNode::OnHeartbeat(const lcm::ReceiveBuffer*, const std::string&, const heartbeat_t* m) {
  if (m->run_id != options_.run_id) {
    ++foreign_;
    return;
  }
  if (m->role != "actor") return;
  Actor& a = actors_[m->sender];
  a.seen = Clock::now();
  if (m->state == "stopping") {
    if (a.alive) {
      a.alive = false;
      for (auto& [id, j] : jobs_)
        if (j.actor == m->sender && !j.done) Requeue(id);
    }
  } else {
    a.alive = true;
  }
}

void CoordinatorNode::OnStatus(const lcm::ReceiveBuffer*, const std::string&, const learner_status_t* s) {
  if (s->run_id != options_.run_id) {
    ++foreign_;
    return;
  }
  learner_seen_ = true;
  learner_version_ = std::max(learner_version_, s->weight_version);
  for (int64_t id : s->open_jobs) {
    auto it = jobs_.find(id);
    if (it != jobs_.end()) it->second.done = true;
  }
  std::map<int64_t, int> rejected;
  for (int64_t id : s->rejected_jobs) ++rejected[id];
  for (const auto& [id, count] : rejected) {
    auto it = jobs_.find(id);
    if (it == jobs_.end() || it->second.done || count <= it->second.rejections_handled) continue;
    it->second.rejections_handled = count;
    if (!it->second.actor.empty()) Requeue(id);
  }
  for (int i = 0; i < s->num_done; ++i) {
    auto g = groups_.find(s->done_group[i]);
    if (g == groups_.end() || g->second.finished) continue;
    g->second.finished = true;
    for (int64_t id : g->second.jobs) {
      Job& j = jobs_.at(id);
      j.done = true;
      if (!j.actor.empty()) retransmit_.Drop(j.msg.seq);
    }
    if (g->second.iteration != iteration_) continue;
    current_.rollouts += s->done_rollouts[i];
    current_.critic_calls += s->done_critic_calls[i];
    current_.mean_reward += s->done_reward_sum[i];  // a sum until the iteration ends
    current_.weight_version = std::max(current_.weight_version, s->done_version[i]);
    Slot& slot = slots_.at(g->second.slot);
    if (s->done_used[i]) {
      ++current_.groups_used;
      ++groups_used_;
      slot.resolved = true;
    } else {
      ++current_.groups_dropped;
      ++groups_dropped_;
      if (slot.attempt < config_.refills) {
        ++slot.attempt;
        NewGroup(g->second.slot);
      } else {
        slot.resolved = true;
      }
    }
  }
  // Queued copies of jobs that are done need not run.
  queue_.erase(std::remove_if(queue_.begin(), queue_.end(), [&](int64_t id) { return jobs_.at(id).done; }),
               queue_.end());
}

void CoordinatorNode::StartIteration(int iteration) {
  iteration_ = iteration;
  current_ = CoordinatorIteration();
  current_.iteration = iteration;
  current_.stage = config_.horizon.Stage(iteration);
  current_.weight_version = learner_version_;
  for (int t : tasks_) current_.horizon = std::max(current_.horizon, HorizonOf(t, iteration));
  iteration_start_ = Clock::now();
  slots_.clear();
  for (int t : tasks_) slots_.push_back({t, 0, -1, false});
  for (size_t i = 0; i < slots_.size(); ++i) NewGroup(i);
  PublishStage(false);
}

void CoordinatorNode::NewGroup(size_t slot_index) {
  Slot& slot = slots_[slot_index];
  slot.group_id = next_group_++;
  GroupInfo info;
  info.iteration = iteration_;
  info.slot = slot_index;
  const uint64_t init = TttInitSeed(config_.seed, iteration_, slot.task, slot.attempt);
  for (int g = 0; g < config_.group; ++g) {
    Job j;
    j.msg.run_id = options_.run_id;
    j.msg.sender = options_.sender;
    j.msg.job_id = next_job_++;
    j.msg.suite = config_.suite;
    j.msg.task = slot.task;
    j.msg.init_seed = static_cast<int64_t>(init);
    j.msg.rollout_seed = static_cast<int64_t>(TttRolloutSeed(config_.seed, init, g));
    j.msg.group_id = slot.group_id;
    j.msg.group_size = config_.group;
    j.msg.member = g;
    j.msg.horizon = HorizonOf(slot.task, iteration_);
    j.msg.reward_mode = config_.reward;
    j.msg.temperature = config_.temperature;
    j.msg.tau = static_cast<float>(config_.tau);
    info.jobs.push_back(j.msg.job_id);
    queue_.push_back(j.msg.job_id);
    jobs_.emplace(j.msg.job_id, std::move(j));
  }
  groups_.emplace(slot.group_id, std::move(info));
}

void CoordinatorNode::Requeue(int64_t job_id) {
  Job& j = jobs_.at(job_id);
  if (j.done) return;
  if (!j.actor.empty()) retransmit_.Drop(j.msg.seq);
  j.actor.clear();
  if (std::find(queue_.begin(), queue_.end(), job_id) == queue_.end()) queue_.push_front(job_id);
  ++jobs_reissued_;
  ++current_.jobs_reissued;
}

void CoordinatorNode::Dispatch() {
  if (!learner_seen_ || queue_.empty()) return;
  std::vector<std::string> live;
  for (const auto& [id, a] : actors_)
    if (a.alive) live.push_back(id);
  if (live.empty()) return;
  std::map<std::string, int> outstanding;
  for (const auto& [id, j] : jobs_)
    if (!j.done && !j.actor.empty()) ++outstanding[j.actor];
  for (size_t k = 0; k < live.size() && !queue_.empty(); ++k) {
    const std::string& actor = live[(round_robin_ + k) % live.size()];
    while (outstanding[actor] < config_.jobs_per_actor && !queue_.empty()) {
      const int64_t id = queue_.front();
      queue_.pop_front();
      Job& j = jobs_.at(id);
      j.actor = actor;
      j.assigned_at = Clock::now();
      j.msg.target = actor;
      j.msg.seq = next_seq_++;
      j.msg.weight_version = learner_version_;
      j.msg.utime = NowMicros();
      seq_to_job_[j.msg.seq] = id;
      const job_t msg = j.msg;
      retransmit_.Add(msg.seq, [this, msg] { lcm_->publish(job_channel_, &msg); });
      ++outstanding[actor];
      ++jobs_issued_;
    }
  }
  ++round_robin_;
}

void CoordinatorNode::CheckLiveness() {
  for (auto& [name, a] : actors_) {
    if (!a.alive || Since(a.seen) < config_.actor_timeout_s) continue;
    a.alive = false;
    ++actors_lost_;
    std::fprintf(stderr, "%s: actor %s silent for %.1f s: its jobs go to others\n", options_.sender.c_str(),
                 name.c_str(), Since(a.seen));
    for (auto& [id, j] : jobs_)
      if (j.actor == name && !j.done) Requeue(id);
  }
  for (auto& [id, j] : jobs_)
    if (!j.done && !j.actor.empty() && Since(j.assigned_at) > config_.job_timeout_s) Requeue(id);
}

void CoordinatorNode::PublishStage(bool done) {
  stage_t s;
  s.utime = NowMicros();
  s.run_id = options_.run_id;
  s.iteration = iteration_;
  s.stage = current_.stage;
  s.horizon = current_.horizon;
  s.weight_version = learner_version_;
  s.done = done;
  lcm_->publish(stage_channel_, &s);
  last_stage_ = Clock::now();
}

void CoordinatorNode::WriteRunState(bool done) const {
  if (options_.out_dir.empty()) return;
  long unfinished = 0;
  for (const auto& [id, g] : groups_) unfinished += !g.finished;
  nlohmann::json j = {{"run_id", options_.run_id},
                      {"done", done},
                      {"iterations", config_.iterations},
                      {"iterations_done", done ? config_.iterations : iteration_},
                      {"weight_version", learner_version_},
                      {"groups", groups_.size()},
                      {"groups_unfinished", unfinished},
                      {"groups_used", groups_used_},
                      {"groups_dropped", groups_dropped_},
                      {"jobs", jobs_.size()},
                      {"jobs_issued", jobs_issued_},
                      {"jobs_reissued", jobs_reissued_},
                      {"actors_seen", actors_.size()},
                      {"actors_lost", actors_lost_}};
  const std::string path = options_.out_dir + "/run_state.json";
  {
    std::ofstream f(path + ".partial", std::ios::trunc);
    f << j.dump(2) << "\n";
  }
  std::rename((path + ".partial").c_str(), path.c_str());
}

bool CoordinatorNode::Run(const std::function<bool()>& stop,
                          const std::function<void(const CoordinatorIteration&)>& report) {
  StartIteration(0);
  while (!stop()) {
    lcm_->handleTimeout(10);
    CheckLiveness();
    Dispatch();
    retransmit_.Poll();
    heartbeat_.Maybe("busy", learner_version_, 0.0f, Counters());
    if (Since(last_stage_) >= config_.status_period_s) PublishStage(false);
    const bool complete = std::all_of(slots_.begin(), slots_.end(), [](const Slot& s) { return s.resolved; });
    if (!complete) continue;
    current_.seconds = Since(iteration_start_);
    const double sum = current_.mean_reward;
    current_.mean_reward = current_.rollouts ? sum / current_.rollouts : 0.0;
    if (metrics_.is_open()) {
      nlohmann::json line = {{"iteration", current_.iteration},   {"stage", current_.stage},
                             {"horizon", current_.horizon},       {"weight_version", current_.weight_version},
                             {"mean_reward", current_.mean_reward}, {"critic_calls", current_.critic_calls},
                             {"rollouts", current_.rollouts},     {"groups_used", current_.groups_used},
                             {"groups_dropped", current_.groups_dropped}, {"jobs_reissued", current_.jobs_reissued},
                             {"seconds", current_.seconds}};
      metrics_ << line.dump() << "\n" << std::flush;
    }
    if (report) report(current_);
    WriteRunState(false);
    if (iteration_ + 1 >= config_.iterations) {
      WriteRunState(true);
      const auto end = Clock::now();
      while (Since(end) < options_.done_publish_s && !stop()) {
        PublishStage(true);
        heartbeat_.Maybe("stopping", learner_version_, 0.0f, Counters(), true);
        lcm_->handleTimeout(100);
      }
      return true;
    }
    StartIteration(iteration_ + 1);
  }
  WriteRunState(false);
  return false;
}

}  // namespace evolve
