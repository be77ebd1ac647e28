#include "coordinator/run_plan.h"

#include <algorithm>
#include <cstdio>

#include "actor/sim/init_states.h"
#include "actor/sim/suites.h"
#include "lcmtypes/finished_group.h"

namespace evolve {
namespace {

double Seconds(RunPlan::Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

RunPlan::RunPlan(const TttConfig& config, std::string run_id, std::string sender)
    : config_(config), run_id_(std::move(run_id)), sender_(std::move(sender)), first_dispatch_(Clock::now()) {
  config_.Validate();
  tasks_ = config_.SlotTasks();
}

int RunPlan::HorizonOf(int task, int iteration) const {
  int max_steps = FindTask(config_.suite, task).max_steps;
  if (config_.max_horizon > 0) max_steps = std::min(max_steps, config_.max_horizon);
  return config_.horizon.Horizon(iteration, max_steps);
}

int RunPlan::MaxHorizonOf(int i) const {
  int h = 0;
  for (int t : tasks_) h = std::max(h, HorizonOf(t, i));
  return h;
}

long RunPlan::actors_live() const {
  long live = 0;
  for (const auto& [id, a] : actors_) live += a.alive;
  return live;
}

long RunPlan::groups_unfinished() const {
  long n = 0;
  for (const auto& [id, g] : groups_) n += !g.finished;
  return n;
}

void RunPlan::ActorHeard(const std::string& actor, bool stopping, Clock::time_point now) {
  Actor& a = actors_[actor];
  a.seen = now;
  if (stopping) {
    if (a.alive) {
      a.alive = false;
      for (auto& [id, j] : jobs_)
        if (j.actor == actor && !j.done) Requeue(id);
    }
  } else {
    a.alive = true;
  }
}

bool RunPlan::LearnerStatus(const learner_status_t& s, Clock::time_point now) {
  // Follow one learner; another sender is taken only when that one has been silent for a
  // while (a restarted learner), never alongside it.
  if (!learner_.empty() && s.sender != learner_ && Seconds(now - last_learner_status_) < 5.0) {
    ++foreign_sender_;
    return false;
  }
  if (!learner_.empty() && s.sender != learner_) {
    // A restarted learner: rollouts of groups it never finished died with the old one, so
    // their jobs run again (it refuses the ones its checkpoint already holds).
    std::fprintf(stderr, "%s: learner %s replaces %s\n", sender_.c_str(), s.sender.c_str(), learner_.c_str());
    for (auto& [id, j] : jobs_) {
      if (!j.done || groups_.at(j.msg.group_id).finished) continue;
      j.done = false;
      if (j.actor.empty()) continue;
      Requeue(id);
    }
  }
  learner_ = s.sender;
  last_learner_status_ = now;
  learner_seen_ = true;
  learner_version_ = std::max(learner_version_, s.weight_version);
  for (int64_t id : s.open_jobs) {
    auto it = jobs_.find(id);
    if (it != jobs_.end()) it->second.done = true;
  }
  std::map<int64_t, int> rejected;
  for (int64_t id : s.rejected_jobs) ++rejected[id];
  for (const auto& [id, count] : rejected) {
    auto it = jobs_.find(id);
    if (it == jobs_.end() || it->second.done || count <= it->second.rejections_handled) continue;
    it->second.rejections_handled = count;
    if (!it->second.actor.empty()) Requeue(id);
  }
  for (int i = 0; i < s.num_done; ++i) {
    const FinishedGroup done = FinishedAt(s, i);
    auto g = groups_.find(done.group);
    if (g == groups_.end() || g->second.finished) continue;
    g->second.finished = true;
    for (int64_t id : g->second.jobs) {
      Job& j = jobs_.at(id);
      j.done = true;
      if (!j.actor.empty()) Cancel(j.msg.seq);
    }
    auto it = open_.find(g->second.iteration);
    if (it == open_.end()) continue;
    Iteration& iter = it->second;
    iter.metrics.rollouts += done.rollouts;
    iter.metrics.critic_calls += done.critic_calls;
    iter.reward_sum += done.reward_sum;
    iter.metrics.weight_version = std::max(iter.metrics.weight_version, done.version);
    Slot& slot = iter.slots.at(g->second.slot);
    if (done.used) {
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
  PruneQueue();
  return true;
}

void RunPlan::PruneQueue() {
  queue_.erase(std::remove_if(queue_.begin(), queue_.end(), [&](int64_t id) { return jobs_.at(id).done; }),
               queue_.end());
}

bool RunPlan::Iteration::Complete() const {
  return std::all_of(slots.begin(), slots.end(), [](const Slot& s) { return s.resolved; });
}

bool RunPlan::MaybeStartIteration(Clock::time_point now) {
  if (next_iteration_ == 0 && open_.empty() && iteration_ == 0) {
    StartIteration(0, now);
    return true;
  }
  // Synchronous: the next iteration waits until this one is reported (its updates are
  // then applied and the learner's version is the one to sample the next with).
  if (config_.synchronous) {
    if (!open_.empty() || next_iteration_ != iteration_ || next_iteration_ >= config_.iterations) return false;
    StartIteration(next_iteration_, now);
    return true;
  }
  // Nothing left to hand out: start the next iteration (at most one ahead).
  if (queue_.empty() && next_iteration_ < config_.iterations && next_iteration_ <= iteration_ + 1) {
    StartIteration(next_iteration_, now);
    return true;
  }
  return false;
}

void RunPlan::StartIteration(int iteration, Clock::time_point now) {
  Iteration& it = open_[iteration];
  it.metrics.iteration = iteration;
  it.metrics.stage = config_.horizon.Stage(iteration);
  it.metrics.weight_version = learner_version_;
  it.metrics.horizon = MaxHorizonOf(iteration);
  it.start = now;
  for (int t : tasks_) it.slots.push_back({t, 0, -1, false});
  for (size_t i = 0; i < it.slots.size(); ++i) NewGroup(iteration, i);
  next_iteration_ = iteration + 1;
}

void RunPlan::NewGroup(int iteration, size_t slot_index) {
  Slot& slot = open_.at(iteration).slots[slot_index];
  slot.group_id = next_group_++;
  const int64_t first = next_job_;
  next_job_ += config_.group;
  MakeJobs(iteration, slot_index, slot.group_id, first);
}

void RunPlan::MakeJobs(int iteration, size_t slot_index, int64_t group_id, int64_t first_job) {
  const Slot& slot = open_.at(iteration).slots[slot_index];
  GroupInfo info;
  info.iteration = iteration;
  info.slot = slot_index;
  info.attempt = slot.attempt;
  const uint64_t init = TttInitSeed(config_.seed, iteration, slot.task, slot.attempt);
  for (int g = 0; g < config_.group; ++g) {
    Job j;
    j.msg.run_id = run_id_;
    j.msg.sender = sender_;
    j.msg.job_id = first_job + g;
    j.msg.suite = config_.suite;
    j.msg.task = slot.task;
    j.msg.init_seed = static_cast<int64_t>(init);
    j.msg.rollout_seed = static_cast<int64_t>(TttRolloutSeed(config_.seed, init, g));
    j.msg.group_id = group_id;
    j.msg.iteration = iteration;
    j.msg.attempt = slot.attempt;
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

void RunPlan::Requeue(int64_t job_id) {
  Job& j = jobs_.at(job_id);
  if (j.done) return;
  if (!j.actor.empty()) Cancel(j.msg.seq);
  j.actor.clear();
  if (std::find(queue_.begin(), queue_.end(), job_id) == queue_.end()) queue_.push_front(job_id);
  ++jobs_reissued_;
  auto it = open_.find(groups_.at(j.msg.group_id).iteration);
  if (it != open_.end()) ++it->second.metrics.jobs_reissued;
}

std::vector<job_t> RunPlan::Dispatch(Clock::time_point now, int64_t utime) {
  std::vector<job_t> out;
  if (!learner_seen_ || queue_.empty()) return out;
  std::vector<std::string> live;
  for (const auto& [id, a] : actors_)
    if (a.alive) live.push_back(id);
  if (live.empty()) return out;
  std::map<std::string, int> outstanding;
  for (const auto& [id, j] : jobs_)
    if (!j.done && !j.actor.empty()) ++outstanding[j.actor];
  for (size_t k = 0; k < live.size() && !queue_.empty(); ++k) {
    const std::string& actor = live[(round_robin_ + k) % live.size()];
    while (outstanding[actor] < config_.JobsHeldPerActor() && !queue_.empty()) {
      const int64_t id = queue_.front();
      queue_.pop_front();
      Job& j = jobs_.at(id);
      j.actor = actor;
      j.assigned_at = now;
      j.msg.target = actor;
      j.msg.seq = next_seq_++;
      if (config_.synchronous) {
        // The weights the iteration started with, for every rollout of it.
        // (Fixed at its first dispatch, when a learner has been heard.)
        auto it = open_.find(j.msg.iteration);
        if (it != open_.end() && it->second.sample_version < 0) it->second.sample_version = learner_version_;
        j.msg.weight_version = it != open_.end() ? it->second.sample_version : learner_version_;
      } else {
        // The newest weights but one: an actor need not wait for a broadcast still arriving,
        // and its rollout stays well inside max_staleness.
        j.msg.weight_version = std::max<int64_t>(0, learner_version_ - 1);
      }
      j.msg.utime = utime;
      if (jobs_issued_ == 0) first_dispatch_ = now;
      out.push_back(j.msg);
      ++outstanding[actor];
      ++jobs_issued_;
    }
  }
  ++round_robin_;
  return out;
}

void RunPlan::CheckLiveness(Clock::time_point now) {
  for (auto& [name, a] : actors_) {
    if (!a.alive || Seconds(now - a.seen) < config_.actor_timeout_s) continue;
    a.alive = false;
    ++actors_lost_;
    std::fprintf(stderr, "%s: actor %s silent for %.1f s: its jobs go to others\n", sender_.c_str(), name.c_str(),
                 Seconds(now - a.seen));
    for (auto& [id, j] : jobs_)
      if (j.actor == name && !j.done) Requeue(id);
  }
  for (auto& [id, j] : jobs_)
    if (!j.done && !j.actor.empty() && Seconds(now - j.assigned_at) > config_.job_timeout_s) Requeue(id);
}

std::optional<CoordinatorIteration> RunPlan::TakeFinishedIteration(Clock::time_point now) {
  auto it = open_.find(iteration_);
  if (it == open_.end() || !it->second.Complete()) return std::nullopt;
  CoordinatorIteration m = it->second.metrics;
  m.seconds = Seconds(now - it->second.start);
  m.mean_reward = m.rollouts ? it->second.reward_sum / m.rollouts : 0.0;
  open_.erase(it);
  ++iteration_;
  return m;
}

}  // namespace evolve
