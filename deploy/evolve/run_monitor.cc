#include "deploy/evolve/run_monitor.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "lcmtypes/finished_group.h"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/typed_subscription.h"

namespace evolve::cli {
namespace {
// Counted group ids kept per run: 16 times the learner status's window of 256.
constexpr size_t kCountedKept = 4096;

double CounterOf(const heartbeat_t& h, const std::string& name) {
  for (int i = 0; i < h.num_counters; ++i)
    if (h.counter_names[i] == name) return h.counter_values[i];
  return 0;
}
}  // namespace

std::string RateCounter(const std::string& role) {
  if (role == "actor") return "jobs_done";
  if (role == "critic") return "requests";
  if (role == "learner") return "rollouts_accepted";
  if (role == "coordinator") return "jobs_issued";
  return "";
}

RunMonitor::RunMonitor(lcm::LCM* lcm, std::string run_id, double silent_after_s)
    : run_id_(std::move(run_id)), silent_after_s_(silent_after_s) {
  // Decoding subscriptions: a hostile datagram is counted, it cannot end the monitor.
  auto channel = [&](const std::string& noun) {
    return run_id_.empty() ? "EVOLVE_.*_" + noun : RunChannel(run_id_, noun);
  };
  subscriptions_.push_back(std::make_shared<TypedSubscription<heartbeat_t>>(
      lcm, channel("HEARTBEAT"), [this](const heartbeat_t& m) { OnHeartbeat(m); }, &malformed_,
      RunScope{run_id_, nullptr}));
  subscriptions_.push_back(std::make_shared<TypedSubscription<stage_t>>(
      lcm, channel("STAGE"), [this](const stage_t& m) { OnStage(m); }, &malformed_,
      RunScope{run_id_, nullptr}));
  subscriptions_.push_back(std::make_shared<TypedSubscription<learner_status_t>>(
      lcm, channel("STATUS"), [this](const learner_status_t& m) { OnStatus(m); }, &malformed_,
      RunScope{run_id_, nullptr}));
  subscriptions_.push_back(std::make_shared<TypedSubscription<frame_t>>(
      lcm, channel("FRAME"), [this](const frame_t& m) { OnFrame(m); }, &malformed_, RunScope{run_id_, nullptr}));
}

long RunMonitor::messages() const {
  std::lock_guard<std::mutex> l(mu_);
  return messages_;
}

void RunMonitor::OnFrame(const frame_t& m) {
  std::lock_guard<std::mutex> l(mu_);
  Seen(m.utime);
  if (m.format != "jpeg" || m.size != static_cast<int32_t>(m.data.size())) return;
  frame_t& f = runs_[m.run_id].frames[m.sender];
  if (m.utime >= f.utime) f = m;
}

bool RunMonitor::Frame(const std::string& run_id, const std::string& sender, std::string* jpeg) const {
  std::lock_guard<std::mutex> l(mu_);
  auto r = runs_.find(run_id);
  if (r == runs_.end()) return false;
  auto f = r->second.frames.find(sender);
  if (f == r->second.frames.end()) return false;
  jpeg->assign(f->second.data.begin(), f->second.data.end());
  return true;
}

void RunMonitor::Seen(int64_t utime) {
  ++messages_;
  now_utime_ = std::max(now_utime_, utime);
}

void RunMonitor::OnHeartbeat(const heartbeat_t& m) {
  std::lock_guard<std::mutex> l(mu_);
  Seen(m.utime);
  Process& p = runs_[m.run_id].processes[m.sender];
  if (p.first_utime == 0) {
    p.first_utime = m.utime;
    p.first_value = CounterOf(m, RateCounter(m.role));
  }
  if (m.utime >= p.last.utime) p.last = m;
}

void RunMonitor::OnStage(const stage_t& m) {
  std::lock_guard<std::mutex> l(mu_);
  Seen(m.utime);
  Run& r = runs_[m.run_id];
  // Every republished stage carries its iteration's start: the same whichever arrives first.
  if (m.iteration_utime > 0) r.iteration_start[m.iteration] = m.iteration_utime;
  if (!r.has_stage || m.utime >= r.stage.utime) r.stage = m;
  r.has_stage = true;
}

void RunMonitor::OnStatus(const learner_status_t& m) {
  std::lock_guard<std::mutex> l(mu_);
  Seen(m.utime);
  Run& r = runs_[m.run_id];
  // Each finished group counts once, towards the iteration and at the time the learner
  // says (fields of the group itself, in every status that lists it): the curves do not
  // depend on which status arrived first, whether one was lost, or how the stage and the
  // status messages interleaved.
  for (int i = 0; i < m.num_done; ++i) {
    const FinishedGroup g = FinishedAt(m, i);
    if (!r.counted_groups.insert(g.group).second) continue;
    r.counted_order.push_back(g.group);
    if (r.counted_order.size() > kCountedKept) {
      r.counted_groups.erase(r.counted_order.front());
      r.counted_order.pop_front();
    }
    Point& p = r.history[std::max(g.iteration, 0)];
    p.reward_sum += g.reward_sum;
    p.rollouts += g.rollouts;
    p.critic_calls += g.critic_calls;
    p.first_utime = p.first_utime ? std::min(p.first_utime, g.utime) : g.utime;
    p.end_utime = std::max(p.end_utime, g.utime);
  }
  if (!r.has_status || m.utime >= r.status.utime) r.status = m;
  r.has_status = true;
}

nlohmann::json RunMonitor::Snapshot() const {
  std::lock_guard<std::mutex> l(mu_);
  return SnapshotLocked();
}

nlohmann::json RunMonitor::SnapshotLocked() const {
  nlohmann::json out = {{"runs", nlohmann::json::object()}};
  for (const auto& [id, r] : runs_) {
    nlohmann::json run = {{"iteration", r.has_stage ? r.stage.iteration : -1},
                          {"stage", r.has_stage ? r.stage.stage : -1},
                          {"horizon", r.has_stage ? r.stage.horizon : 0},
                          {"done", r.has_stage && r.stage.done},
                          {"weight_version", r.has_status ? r.status.weight_version : -1}};
    // Recent mean reward and critic calls: the learner's last ten finished groups.
    double reward = 0;
    long rollouts = 0, calls = 0;
    if (r.has_status) {
      for (int i = std::max(0, r.status.num_done - 10); i < r.status.num_done; ++i) {
        reward += r.status.done_reward_sum[i];
        rollouts += r.status.done_rollouts[i];
      }
      for (int i = 0; i < r.status.num_done; ++i) calls += r.status.done_critic_calls[i];
    }
    run["mean_reward"] = rollouts ? reward / rollouts : 0.0;
    run["critic_calls"] = calls;
    run["rollouts_accepted"] = r.has_status ? r.status.rollouts_accepted : 0;
    run["processes"] = nlohmann::json::array();
    for (const auto& [sender, p] : r.processes) {
      const double age = (now_utime_ - p.last.utime) * 1e-6;
      const std::string counter = RateCounter(p.last.role);
      const double span = (p.last.utime - p.first_utime) * 1e-6;
      const double rate = span > 0 ? (CounterOf(p.last, counter) - p.first_value) / span : 0.0;
      run["processes"].push_back({{"sender", sender},
                                  {"role", p.last.role},
                                  {"host", p.last.host},
                                  {"pid", p.last.pid},
                                  {"state", p.last.state},
                                  {"silent", p.last.state != "stopping" && age > silent_after_s_},
                                  {"last_heartbeat_age_s", age},
                                  {"weight_version", p.last.weight_version},
                                  {"rate", rate},
                                  {"rate_counter", counter}});
    }
    run["history"] = nlohmann::json::array();
    for (const auto& [it, p] : r.history) {
      if (r.has_stage && !r.stage.done && it >= r.stage.iteration) continue;  // still running
      // From the iteration's start (the stage's; the first group's if no stage was heard).
      auto start = r.iteration_start.find(it);
      const double span = (p.end_utime - (start != r.iteration_start.end() ? start->second : p.first_utime)) * 1e-6;
      run["history"].push_back({{"iteration", it},
                                {"mean_reward", p.rollouts ? p.reward_sum / p.rollouts : 0.0},
                                {"critic_calls", p.critic_calls},
                                {"rollouts", p.rollouts},
                                {"rollouts_per_s", span > 0 ? p.rollouts / span : 0.0}});
    }
    run["frames"] = nlohmann::json::array();
    for (const auto& [sender, f] : r.frames)
      run["frames"].push_back({{"sender", sender}, {"suite", f.suite}, {"task", f.task}, {"step", f.step},
                               {"progress", f.progress}, {"age_s", (now_utime_ - f.utime) * 1e-6}, {"bytes", f.size}});
    out["runs"][id] = run;
  }
  return out;
}

std::string RunMonitor::Render() const {
  const nlohmann::json s = Snapshot();
  std::ostringstream o;
  if (s["runs"].empty()) o << "no run heard yet (" << messages_ << " messages)\n";
  char line[256];
  for (const auto& [id, r] : s["runs"].items()) {
    std::snprintf(line, sizeof(line),
                  "run %s  iteration %d  stage %d  horizon %d  weight version %lld  mean reward %.3f  critic calls %ld  "
                  "rollouts %lld%s\n",
                  id.c_str(), r["iteration"].get<int>(), r["stage"].get<int>(), r["horizon"].get<int>(),
                  static_cast<long long>(r["weight_version"].get<int64_t>()), r["mean_reward"].get<double>(),
                  r["critic_calls"].get<long>(), static_cast<long long>(r["rollouts_accepted"].get<int64_t>()),
                  r["done"].get<bool>() ? "  (done)" : "");
    o << line;
    std::snprintf(line, sizeof(line), "  %-32s %-12s %-10s %8s %-9s %9s %7s  %s\n", "process", "role", "host", "pid",
                  "state", "heard", "version", "throughput");
    o << line;
    for (const auto& p : r["processes"]) {
      std::snprintf(line, sizeof(line), "  %-32.32s %-12s %-10.10s %8d %-9s %7.1f s %7lld  %.2f %s/s%s\n",
                    p["sender"].get<std::string>().c_str(), p["role"].get<std::string>().c_str(),
                    p["host"].get<std::string>().c_str(), p["pid"].get<int>(), p["state"].get<std::string>().c_str(),
                    p["last_heartbeat_age_s"].get<double>(), static_cast<long long>(p["weight_version"].get<int64_t>()),
                    p["rate"].get<double>(), p["rate_counter"].get<std::string>().c_str(),
                    p["silent"].get<bool>() ? "   << SILENT" : "");
      o << line;
    }
  }
  return o.str();
}

}  // namespace evolve::cli
