#include "coordinator/coordinator_state.h"

#include <fstream>
#include <sstream>

#include "learner/nn/atomic_file.h"

namespace evolve {

nlohmann::json CoordinatorState::Encode(const RunPlan& p) {
  nlohmann::json open = nlohmann::json::array(), groups = nlohmann::json::array();
  for (const auto& [it, iter] : p.open_) {
    nlohmann::json slots = nlohmann::json::array();
    for (const RunPlan::Slot& s : iter.slots) slots.push_back({s.task, s.attempt, s.group_id, s.resolved});
    const CoordinatorIteration& m = iter.metrics;
    open.push_back({{"iteration", it}, {"reward_sum", iter.reward_sum}, {"slots", slots}, {"sample_version", iter.sample_version},
                    {"metrics", {m.stage, m.horizon, m.weight_version, m.critic_calls, m.rollouts, m.groups_used,
                                 m.groups_dropped, m.jobs_reissued}}});
  }
  for (const auto& [id, g] : p.groups_)
    if (p.open_.count(g.iteration)) groups.push_back({id, g.iteration, g.slot, g.finished, g.jobs.front()});
  return {{"run_id", p.run_id_},         {"iteration", p.iteration_},
          {"next_iteration", p.next_iteration_}, {"next_job", p.next_job_},
          {"next_group", p.next_group_}, {"jobs_issued", p.jobs_issued_},
          {"jobs_reissued", p.jobs_reissued_}, {"actors_lost", p.actors_lost_},
          {"groups_used", p.groups_used_}, {"groups_dropped", p.groups_dropped_},
          {"open", open},                {"groups", groups}};
}

bool CoordinatorState::Decode(const nlohmann::json& st, const std::string& where, RunPlan* p, std::string* error) {
  try {
    const std::string stored = st.value("run_id", std::string());
    if (stored != p->run_id_) {
      *error = where + " belongs to run '" + stored + "', not to this run '" + p->run_id_ + "'";
      return false;
    }
    p->iteration_ = st.at("iteration");
    p->next_iteration_ = st.at("next_iteration");
    p->next_job_ = st.at("next_job");
    p->next_group_ = st.at("next_group");
    p->jobs_issued_ = st.at("jobs_issued");
    p->jobs_reissued_ = st.at("jobs_reissued");
    p->actors_lost_ = st.at("actors_lost");
    p->groups_used_ = st.at("groups_used");
    p->groups_dropped_ = st.at("groups_dropped");
    for (const auto& o : st.at("open")) {
      RunPlan::Iteration& iter = p->open_[o.at("iteration").get<int>()];
      iter.reward_sum = o.at("reward_sum");
      iter.sample_version = o.value("sample_version", int64_t{-1});
      iter.start = RunPlan::Clock::now();
      const auto& m = o.at("metrics");
      iter.metrics.iteration = o.at("iteration");
      iter.metrics.stage = m.at(0);
      iter.metrics.horizon = m.at(1);
      iter.metrics.weight_version = m.at(2);
      iter.metrics.critic_calls = m.at(3);
      iter.metrics.rollouts = m.at(4);
      iter.metrics.groups_used = m.at(5);
      iter.metrics.groups_dropped = m.at(6);
      iter.metrics.jobs_reissued = m.at(7);
      for (const auto& s : o.at("slots"))
        iter.slots.push_back({s.at(0), s.at(1), s.at(2).get<int64_t>(), s.at(3)});
    }
    for (const auto& g : st.at("groups")) {
      const int it = g.at(1);
      const size_t slot = g.at(2);
      if (!p->open_.count(it) || slot >= p->open_.at(it).slots.size())
        throw std::out_of_range("a group of iteration " + std::to_string(it) + " slot " + std::to_string(slot) +
                                " that is not open");
      p->MakeJobs(it, slot, g.at(0).get<int64_t>(), g.at(4).get<int64_t>());
      RunPlan::GroupInfo& info = p->groups_.at(g.at(0).get<int64_t>());
      info.finished = g.at(3);
      if (info.finished)
        for (int64_t id : info.jobs) p->jobs_.at(id).done = true;
    }
  } catch (const std::exception& e) {
    *error = where + ": " + e.what();
    return false;
  }
  return true;
}

void CoordinatorState::CloseReported(const std::string& metrics_text, RunPlan* p) {
  // An iteration whose metrics line was written just before the stop is over.
  std::istringstream in(metrics_text);
  for (std::string line; std::getline(in, line);) {
    try {
      const int done = nlohmann::json::parse(line).at("iteration").get<int>();
      p->open_.erase(done);
      p->iteration_ = std::max(p->iteration_, done + 1);
    } catch (const std::exception&) {
      break;  // a line cut short by the stop
    }
  }
  for (auto& [id, g] : p->groups_)
    if (!p->open_.count(g.iteration))
      for (int64_t j : g.jobs) p->jobs_.at(j).done = true;
  p->PruneQueue();
}

bool CoordinatorState::Save(const RunPlan& plan, std::string* error) {
  if (out_dir_.empty()) return true;
  const std::string text = Encode(plan).dump() + "\n";
  if (text == last_) return true;  // unchanged: no write (it is asked on every status)
  if (!nn::AtomicWriteFile(path(), text, error)) return false;
  last_ = text;
  ++writes_;
  return true;
}

bool CoordinatorState::Load(RunPlan* plan, std::string* error) {
  std::ifstream f(path());
  if (out_dir_.empty() || !f) {
    *error = "no " + path();
    return false;
  }
  nlohmann::json st;
  try {
    st = nlohmann::json::parse(f);
  } catch (const std::exception& e) {
    *error = path() + ": " + e.what();
    return false;
  }
  if (!Decode(st, path(), plan, error)) return false;
  std::ifstream m(out_dir_ + "/metrics.jsonl");
  std::stringstream ss;
  ss << m.rdbuf();
  CloseReported(ss.str(), plan);
  return true;
}

}  // namespace evolve
