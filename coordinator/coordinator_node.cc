#include "coordinator/coordinator_node.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "actor/sim/init_states.h"
#include "learner/nn/atomic_file.h"
#include "actor/sim/suites.h"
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
      retransmit_({options_.config.retransmit_first_s, 2.0, options_.config.retransmit_max_s}) {
  config_.Validate();
  tasks_ = config_.tasks;
  if (tasks_.empty())
    for (size_t t = 0; t < FindSuite(config_.suite).tasks.size(); ++t) tasks_.push_back(static_cast<int>(t));
  subscriptions_.push_back(std::make_shared<TypedSubscription<ack_t>>(
      lcm_, RunChannel(options_.run_id, "ACK"), [this](const ack_t& m) { OnAck(nullptr, "", &m); }, &malformed_));
  subscriptions_.push_back(std::make_shared<TypedSubscription<heartbeat_t>>(
      lcm_, RunChannel(options_.run_id, "HEARTBEAT"), [this](const heartbeat_t& m) { OnHeartbeat(nullptr, "", &m); }, &malformed_));
  subscriptions_.push_back(std::make_shared<TypedSubscription<learner_status_t>>(
      lcm_, RunChannel(options_.run_id, "STATUS"), [this](const learner_status_t& m) { OnStatus(nullptr, "", &m); }, &malformed_, "learner"));
}

std::map<std::string, double> CoordinatorNode::Counters() const {
  long live = 0;
  for (const auto& [id, a] : actors_) live += a.alive;
  return {{"iteration", double(iteration_)},     {"jobs_issued", double(jobs_issued_)},
          {"jobs_reissued", double(jobs_reissued_)}, {"jobs_queued", double(queue_.size())},
          {"actors_live", double(live)},          {"actors_lost", double(actors_lost_)},
          {"groups_used", double(groups_used_)},  {"groups_dropped", double(groups_dropped_)},
          {"retransmissions", double(retransmit_.retransmissions())},
          {"state_writes", double(state_writes_)}, {"write_failures", double(write_failures_)},
          {"dropped_foreign_run", double(foreign_)},
          {"dropped_malformed", double(malformed_)},
          {"dropped_unauthenticated", double(MessageAuth::rejected())},
          {"dropped_replay", double(MessageAuth::replays())},
          {"dropped_forged_role", double(MessageAuth::forged_role())},
          {"dropped_foreign_sender", double(foreign_sender_)}};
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
  // Follow one learner; another sender is taken only when that one has been silent for a
  // while (a restarted learner), never alongside it.
  if (!learner_.empty() && s->sender != learner_ && Since(last_learner_status_) < 5.0) {
    ++foreign_sender_;
    return;
  }
  if (!learner_.empty() && s->sender != learner_) {
    // A restarted learner: rollouts of groups it never finished died with the old one, so
    // their jobs run again (it refuses the ones its checkpoint already holds).
    std::fprintf(stderr, "%s: learner %s replaces %s\n", options_.sender.c_str(), s->sender.c_str(), learner_.c_str());
    for (auto& [id, j] : jobs_) {
      if (!j.done || groups_.at(j.msg.group_id).finished) continue;
      j.done = false;
      if (j.actor.empty()) continue;
      Requeue(id);
    }
  }
  learner_ = s->sender;
  last_learner_status_ = Clock::now();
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
    auto it = open_.find(g->second.iteration);
    if (it == open_.end()) continue;
    Iteration& iter = it->second;
    iter.metrics.rollouts += s->done_rollouts[i];
    iter.metrics.critic_calls += s->done_critic_calls[i];
    iter.reward_sum += s->done_reward_sum[i];
    iter.metrics.weight_version = std::max(iter.metrics.weight_version, s->done_version[i]);
    Slot& slot = iter.slots.at(g->second.slot);
    if (s->done_used[i]) {
      ++iter.metrics.groups_used;
      ++groups_used_;
      slot.resolved = true;
    } else {
      ++iter.metrics.groups_dropped;
      ++groups_dropped_;
      if (slot.attempt < config_.refills) {
        ++slot.attempt;
        NewGroup(g->second.iteration, g->second.slot);
      } else {
        slot.resolved = true;
      }
    }
  }
  if (s->num_done > 0) SaveState();
  // Queued copies of jobs that are done need not run.
  queue_.erase(std::remove_if(queue_.begin(), queue_.end(), [&](int64_t id) { return jobs_.at(id).done; }),
               queue_.end());
}

bool CoordinatorNode::Iteration::Complete() const {
  return std::all_of(slots.begin(), slots.end(), [](const Slot& s) { return s.resolved; });
}

void CoordinatorNode::StartIteration(int iteration) {
  Iteration& it = open_[iteration];
  it.metrics.iteration = iteration;
  it.metrics.stage = config_.horizon.Stage(iteration);
  it.metrics.weight_version = learner_version_;
  for (int t : tasks_) it.metrics.horizon = std::max(it.metrics.horizon, HorizonOf(t, iteration));
  it.start = Clock::now();
  for (int t : tasks_) it.slots.push_back({t, 0, -1, false});
  for (size_t i = 0; i < it.slots.size(); ++i) NewGroup(iteration, i);
  next_iteration_ = iteration + 1;
  SaveState();
}

void CoordinatorNode::NewGroup(int iteration, size_t slot_index) {
  Slot& slot = open_.at(iteration).slots[slot_index];
  slot.group_id = next_group_++;
  const int64_t first = next_job_;
  next_job_ += config_.group;
  MakeJobs(iteration, slot_index, slot.group_id, first);
}

void CoordinatorNode::MakeJobs(int iteration, size_t slot_index, int64_t group_id, int64_t first_job) {
  const Slot& slot = open_.at(iteration).slots[slot_index];
  GroupInfo info;
  info.iteration = iteration;
  info.slot = slot_index;
  info.attempt = slot.attempt;
  const uint64_t init = TttInitSeed(config_.seed, iteration, slot.task, slot.attempt);
  for (int g = 0; g < config_.group; ++g) {
    Job j;
    j.msg.run_id = options_.run_id;
    j.msg.sender = options_.sender;
    j.msg.job_id = first_job + g;
    j.msg.suite = config_.suite;
    j.msg.task = slot.task;
    j.msg.init_seed = static_cast<int64_t>(init);
    j.msg.rollout_seed = static_cast<int64_t>(TttRolloutSeed(config_.seed, init, g));
    j.msg.group_id = group_id;
    j.msg.group_size = config_.group;
    j.msg.member = g;
    j.msg.horizon = HorizonOf(slot.task, iteration);
    j.msg.reward_mode = config_.reward;
    j.msg.temperature = config_.temperature;
    j.msg.tau = static_cast<float>(config_.tau);
    info.jobs.push_back(j.msg.job_id);
    queue_.push_back(j.msg.job_id);
    jobs_.emplace(j.msg.job_id, std::move(j));
  }
  groups_.emplace(group_id, std::move(info));
}

void CoordinatorNode::SaveState() const {
  if (options_.out_dir.empty()) return;
  nlohmann::json open = nlohmann::json::array(), groups = nlohmann::json::array();
  for (const auto& [it, iter] : open_) {
    nlohmann::json slots = nlohmann::json::array();
    for (const Slot& s : iter.slots) slots.push_back({s.task, s.attempt, s.group_id, s.resolved});
    const CoordinatorIteration& m = iter.metrics;
    open.push_back({{"iteration", it}, {"reward_sum", iter.reward_sum}, {"slots", slots},
                    {"metrics", {m.stage, m.horizon, m.weight_version, m.critic_calls, m.rollouts, m.groups_used,
                                 m.groups_dropped, m.jobs_reissued}}});
  }
  for (const auto& [id, g] : groups_)
    if (open_.count(g.iteration)) groups.push_back({id, g.iteration, g.slot, g.finished, g.jobs.front()});
  const nlohmann::json state = {{"run_id", options_.run_id},     {"iteration", iteration_},
                                {"next_iteration", next_iteration_}, {"next_job", next_job_},
                                {"next_group", next_group_},     {"jobs_issued", jobs_issued_},
                                {"jobs_reissued", jobs_reissued_}, {"actors_lost", actors_lost_},
                                {"groups_used", groups_used_},   {"groups_dropped", groups_dropped_},
                                {"open", open},                  {"groups", groups}};
  const std::string text = state.dump() + "\n";
  if (text == last_state_) return;  // unchanged: no write (it is called on every status)
  std::string error;
  if (nn::AtomicWriteFile(options_.out_dir + "/coordinator_state.json", text, &error)) {
    last_state_ = text;
    ++state_writes_;
  } else {
    std::fprintf(stderr, "%s: coordinator state not written: %s\n", options_.sender.c_str(), error.c_str());
    ++write_failures_;
  }
}

bool CoordinatorNode::Resume(std::string* error) {
  const std::string path = options_.out_dir + "/coordinator_state.json";
  std::ifstream f(path);
  if (options_.out_dir.empty() || !f) {
    *error = "no " + path;
    return false;
  }
  nlohmann::json st;
  try {
    st = nlohmann::json::parse(f);
    const std::string stored = st.value("run_id", std::string());
    if (stored != options_.run_id) {
      *error = path + " belongs to run '" + stored + "', not to this run '" + options_.run_id + "'";
      return false;
    }
    iteration_ = st["iteration"];
    next_iteration_ = st["next_iteration"];
    next_job_ = st["next_job"];
    next_group_ = st["next_group"];
    jobs_issued_ = st["jobs_issued"];
    jobs_reissued_ = st["jobs_reissued"];
    actors_lost_ = st["actors_lost"];
    groups_used_ = st["groups_used"];
    groups_dropped_ = st["groups_dropped"];
    for (const auto& o : st["open"]) {
      Iteration& iter = open_[o["iteration"].get<int>()];
      iter.reward_sum = o["reward_sum"];
      iter.start = Clock::now();
      const auto& m = o["metrics"];
      iter.metrics.iteration = o["iteration"];
      iter.metrics.stage = m[0];
      iter.metrics.horizon = m[1];
      iter.metrics.weight_version = m[2];
      iter.metrics.critic_calls = m[3];
      iter.metrics.rollouts = m[4];
      iter.metrics.groups_used = m[5];
      iter.metrics.groups_dropped = m[6];
      iter.metrics.jobs_reissued = m[7];
      for (const auto& s : o["slots"]) iter.slots.push_back({s[0], s[1], s[2].get<int64_t>(), s[3]});
    }
    for (const auto& g : st["groups"]) {
      const int it = g[1];
      const size_t slot = g[2];
      MakeJobs(it, slot, g[0].get<int64_t>(), g[4].get<int64_t>());
      GroupInfo& info = groups_.at(g[0].get<int64_t>());
      info.finished = g[3];
      if (info.finished)
        for (int64_t id : info.jobs) jobs_.at(id).done = true;
    }
  } catch (const std::exception& e) {
    *error = path + ": " + e.what();
    return false;
  }
  // An iteration whose metrics line was written just before the stop is over.
  std::ifstream metrics(options_.out_dir + "/metrics.jsonl");
  for (std::string line; std::getline(metrics, line);) {
    try {
      const int done = nlohmann::json::parse(line).at("iteration").get<int>();
      open_.erase(done);
      iteration_ = std::max(iteration_, done + 1);
    } catch (const std::exception&) {
      break;  // a line cut short by the stop
    }
  }
  for (auto& [id, g] : groups_)
    if (!open_.count(g.iteration))
      for (int64_t j : g.jobs) jobs_.at(j).done = true;
  queue_.erase(std::remove_if(queue_.begin(), queue_.end(), [&](int64_t id) { return jobs_.at(id).done; }),
               queue_.end());
  resumed_ = true;
  return true;
}

void CoordinatorNode::Requeue(int64_t job_id) {
  Job& j = jobs_.at(job_id);
  if (j.done) return;
  if (!j.actor.empty()) retransmit_.Drop(j.msg.seq);
  j.actor.clear();
  if (std::find(queue_.begin(), queue_.end(), job_id) == queue_.end()) queue_.push_front(job_id);
  ++jobs_reissued_;
  auto it = open_.find(groups_.at(j.msg.group_id).iteration);
  if (it != open_.end()) ++it->second.metrics.jobs_reissued;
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
      // The newest weights but one: an actor need not wait for a broadcast still arriving,
      // and its rollout stays well inside max_staleness.
      j.msg.weight_version = std::max<int64_t>(0, learner_version_ - 1);
      j.msg.utime = NowMicros();
      seq_to_job_[j.msg.seq] = id;
      if (jobs_issued_ == 0) first_dispatch_ = Clock::now();
      const job_t msg = j.msg;
      retransmit_.Add(msg.seq, [this, msg] { PublishSigned(lcm_, job_channel_, msg); });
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
  stage_t s{};
  s.utime = NowMicros();
  s.run_id = options_.run_id;
  s.iteration = iteration_;
  // After the last iteration, the stage of the last one.
  const int shown = std::min(iteration_, config_.iterations - 1);
  s.stage = config_.horizon.Stage(shown);
  s.horizon = 0;
  for (int t : tasks_) s.horizon = std::max(s.horizon, HorizonOf(t, shown));
  s.weight_version = learner_version_;
  s.done = done;
  PublishSigned(lcm_, stage_channel_, s);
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
  if (!resumed_) StartIteration(0);
  SaveState();
  PublishStage(false);
  while (!stop()) {
    lcm_->handleTimeout(10);
    CheckLiveness();
    // Nothing left to hand out: start the next iteration (at most one ahead).
    if (queue_.empty() && next_iteration_ < config_.iterations && next_iteration_ <= iteration_ + 1)
      StartIteration(next_iteration_);
    Dispatch();
    retransmit_.Poll();
    heartbeat_.Maybe("busy", learner_version_, 0.0f, Counters());
    if (Since(last_stage_) >= config_.status_period_s) PublishStage(false);
    auto it = open_.find(iteration_);
    if (it == open_.end() || !it->second.Complete()) continue;
    CoordinatorIteration m = it->second.metrics;
    m.seconds = Since(it->second.start);
    m.mean_reward = m.rollouts ? it->second.reward_sum / m.rollouts : 0.0;
    if (metrics_.is_open()) {
      nlohmann::json line = {{"iteration", m.iteration},   {"stage", m.stage},
                             {"horizon", m.horizon},       {"weight_version", m.weight_version},
                             {"mean_reward", m.mean_reward}, {"critic_calls", m.critic_calls},
                             {"rollouts", m.rollouts},     {"groups_used", m.groups_used},
                             {"groups_dropped", m.groups_dropped}, {"jobs_reissued", m.jobs_reissued},
                             {"seconds", m.seconds}, {"elapsed_s", Since(first_dispatch_)}};
      metrics_ << line.dump() << "\n" << std::flush;
    }
    if (report) report(m);
    open_.erase(it);
    ++iteration_;
    SaveState();
    WriteRunState(false);
    if (iteration_ >= config_.iterations) {
      WriteRunState(true);
      const auto end = Clock::now();
      // Announce the end for a while, ten times a second (handleTimeout returns at every
      // datagram, this process's own included, so the pace is kept by the clock).
      auto next = Clock::now();
      while (Since(end) < options_.done_publish_s && !stop()) {
        if (Clock::now() >= next) {
          PublishStage(true);
          heartbeat_.Maybe("stopping", learner_version_, 0.0f, Counters(), true);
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
