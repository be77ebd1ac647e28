#include "coordinator/ttt_config.h"

#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "actor/frame_recorder.h"
#include "actor/sim/suites.h"
#include "critic/critic_ensemble.h"
#include "critic/progress_estimator.h"

namespace evolve {
namespace {

using nlohmann::json;

struct Field {
  std::string accepts;
  std::function<void(const json&, TttConfig*)> read;
  std::function<json(const TttConfig&)> write;
};

template <typename T>
Field Number(T TttConfig::*member, double lo, double hi) {
  std::ostringstream accepts;
  accepts << "a number in [" << lo << ", " << hi << "]";
  const bool integral = std::is_integral_v<T>;
  return {integral ? "an integer in [" + std::to_string(static_cast<long long>(lo)) + ", " +
                        std::to_string(static_cast<long long>(hi)) + "]"
                  : accepts.str(),
          [=](const json& v, TttConfig* c) {
            if (!v.is_number() || (integral && !v.is_number_integer())) throw std::invalid_argument("wrong type");
            const double x = v.get<double>();
            if (!(x >= lo && x <= hi)) throw std::invalid_argument("out of range");
            c->*member = static_cast<T>(integral ? static_cast<T>(v.get<long long>()) : static_cast<T>(x));
          },
          [=](const TttConfig& c) { return json(c.*member); }};
}

// A true-or-false key held in `member`.
Field Bool(bool TttConfig::*member) {
  return {"true or false",
          [=](const json& v, TttConfig* c) {
            if (!v.is_boolean()) throw std::invalid_argument("wrong type");
            c->*member = v.get<bool>();
          },
          [=](const TttConfig& c) { return json(c.*member); }};
}

}  // namespace

TttConfig::Execution TttConfig::ParseExecution(const std::string& m) {
  TttConfig::Execution e;
  if (m == "off") return e;
  if (m == "off/1" || m == "off/2" || m == "off/4" || m == "off/8") {
    e.execute_steps = m.back() - '0';
    return e;
  }
  size_t used = 0;
  double d = 0;
  try {
    d = std::stod(m, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != m.size() || !(d >= -2 && d <= 2))
    throw std::invalid_argument("execution '" + m + "' is not off, off/1, off/2, off/4 or a decay in [-2, 2]");
  e.execute_steps = 1;
  e.ensemble_decay = d;
  return e;
}

namespace {

const std::map<std::string, Field>& Fields() {
  static const std::map<std::string, Field> fields = [] {
    std::map<std::string, Field> f;
    f["suite"] = {"one of spatial, object, goal, long",
                  [](const json& v, TttConfig* c) {
                    if (!v.is_string()) throw std::invalid_argument("wrong type");
                    FindSuite(v.get<std::string>());  // throws naming the suites
                    c->suite = v.get<std::string>();
                  },
                  [](const TttConfig& c) { return json(c.suite); }};
    f["tasks"] = {"a list of task indices in [0, 10) (empty: every task)",
                  [](const json& v, TttConfig* c) {
                    if (!v.is_array()) throw std::invalid_argument("wrong type");
                    c->tasks.clear();
                    for (const auto& t : v) {
                      if (!t.is_number_integer() || t.get<int>() < 0 || t.get<int>() >= 10)
                        throw std::invalid_argument("out of range");
                      c->tasks.push_back(t.get<int>());
                    }
                  },
                  [](const TttConfig& c) { return json(c.tasks); }};
    f["reward"] = {"interval, interval-start-check, vanilla, uniform-K (K >= 2), binary or oracle",
                   [](const json& v, TttConfig* c) {
                     if (!v.is_string()) throw std::invalid_argument("wrong type");
                     const std::string r = v.get<std::string>();
                     if (r != "oracle") ProgressOptions::FromName(r);
                     c->reward = r;
                   },
                   [](const TttConfig& c) { return json(c.reward); }};
    f["iterations"] = Number(&TttConfig::iterations, 1, 100000);
    f["group"] = Number(&TttConfig::group, 2, 64);
    f["tau"] = Number(&TttConfig::tau, 1e-6, 1);
    f["temperature"] = Number(&TttConfig::temperature, 1e-3, 10);
    f["seed"] = Number(&TttConfig::seed, 0, 1e12);
    f["refills"] = Number(&TttConfig::refills, 0, 100);
    f["max_horizon"] = Number(&TttConfig::max_horizon, 0, 100000);
    f["horizon_stages"] = {"true or false",
                           [](const json& v, TttConfig* c) {
                             if (!v.is_boolean()) throw std::invalid_argument("wrong type");
                             c->horizon.enabled = v.get<bool>();
                           },
                           [](const TttConfig& c) { return json(c.horizon.enabled); }};
    f["safety_limits"] = Bool(&TttConfig::safety_limits);
    f["synchronous"] = Bool(&TttConfig::synchronous);
    f["commit_final"] = Bool(&TttConfig::commit_final);
    f["reward_peak"] = Bool(&TttConfig::reward_peak);
    f["peak_truncate"] = Bool(&TttConfig::peak_truncate);
    f["greedy_members"] = Number(&TttConfig::greedy_members, 0, 63);
    f["sample_window"] = Number(&TttConfig::sample_window, 0, 255);
    f["freeze_encoder"] = Bool(&TttConfig::freeze_encoder);
    f["execution"] = {"a list of per-task executions, each \"off\", \"off/1\", \"off/2\", \"off/4\" or an ensemble "
                      "decay in [-2, 2] (one entry: every task; empty: whole chunks)",
                      [](const json& v, TttConfig* c) {
                        if (!v.is_array()) throw std::invalid_argument("wrong type");
                        std::vector<std::string> e;
                        for (const auto& x : v) {
                          if (x.is_number()) {
                            std::ostringstream os;
                            os << x.get<double>();
                            e.push_back(os.str());
                          } else if (x.is_string()) {
                            e.push_back(x.get<std::string>());
                          } else {
                            throw std::invalid_argument("wrong type");
                          }
                          TttConfig::ParseExecution(e.back());  // throws for a malformed entry
                        }
                        c->execution = e;
                      },
                      [](const TttConfig& c) { return json(c.execution); }};
    f["horizon_fractions"] = {"a list of fractions increasing strictly to 1.0",
                              [](const json& v, TttConfig* c) {
                                if (!v.is_array() || v.empty()) throw std::invalid_argument("wrong type");
                                HorizonSchedule h = c->horizon;
                                h.fractions.clear();
                                for (const auto& x : v) {
                                  if (!x.is_number()) throw std::invalid_argument("wrong type");
                                  h.fractions.push_back(x.get<double>());
                                }
                                h.Validate();
                                c->horizon = h;
                              },
                              [](const TttConfig& c) { return json(c.horizon.fractions); }};
    f["iterations_per_stage"] = {"an integer in [1, 100000]",
                                 [](const json& v, TttConfig* c) {
                                   if (!v.is_number_integer()) throw std::invalid_argument("wrong type");
                                   if (v.get<long long>() < 1 || v.get<long long>() > 100000)
                                     throw std::invalid_argument("out of range");
                                   c->horizon.iterations_per_stage = v.get<int>();
                                 },
                                 [](const TttConfig& c) { return json(c.horizon.iterations_per_stage); }};
    f["lr"] = Number(&TttConfig::lr, 1e-9, 1);
    f["epochs"] = Number(&TttConfig::epochs, 1, 16);
    f["lr_warmup_steps"] = Number(&TttConfig::lr_warmup_steps, 0, 100000);
    f["groups_per_step"] = Number(&TttConfig::groups_per_step, 0, 1000);
    f["gradient_surgery"] = Bool(&TttConfig::gradient_surgery);
    f["checkpoint_every"] = Number(&TttConfig::checkpoint_every, 0, 100000);
    f["done_checks"] = Number(&TttConfig::done_checks, 1, 16);
    f["critic_ensemble"] = {"min, mean or mean-std",
                            [](const json& v, TttConfig* c) {
                              if (!v.is_string()) throw std::invalid_argument("wrong type");
                              EnsembleRule::FromName(v.get<std::string>());  // throws naming the rules
                              c->critic_ensemble = v.get<std::string>();
                            },
                            [](const TttConfig& c) { return json(c.critic_ensemble); }};
    f["critic_ensemble_k"] = Number(&TttConfig::critic_ensemble_k, 0, 10);
    f["critic_image"] = Number(&TttConfig::critic_image, 0, 128);
    f["advantage_std_floor"] = Number(&TttConfig::advantage_std_floor, 0, 1);
    f["advantage_positive_only"] = Bool(&TttConfig::advantage_positive_only);
    f["kl_beta"] = Number(&TttConfig::kl_beta, 0, 10);
    f["demo_loss"] = Number(&TttConfig::demo_loss, 0, 100);
    f["demo_per_task"] = Number(&TttConfig::demo_per_task, 0, 100000);
    f["demo_frames"] = Number(&TttConfig::demo_frames, 1, 1000000);
    f["demo_batch"] = Number(&TttConfig::demo_batch, 1, 4096);
    f["demo_data"] = {"the path of an HDF5 file of demonstrations (evolve demos), or \"\" for none",
                      [](const json& v, TttConfig* c) {
                        if (!v.is_string()) throw std::invalid_argument("wrong type");
                        c->demo_data = v.get<std::string>();
                      },
                      [](const TttConfig& c) { return json(c.demo_data); }};
    f["trust_region_kl"] = Number(&TttConfig::trust_region_kl, 0, 10);
    f["update_threads"] = Number(&TttConfig::update_threads, 1, 64);
    f["clip_norm"] = Number(&TttConfig::clip_norm, 0, 1e6);
    f["max_staleness"] = Number(&TttConfig::max_staleness, 0, 1000);
    f["actor_timeout_s"] = Number(&TttConfig::actor_timeout_s, 0.1, 3600);
    f["deadman_s"] = Number(&TttConfig::deadman_s, 0, 3600);
    f["frames_hz"] = Number(&TttConfig::frames_hz, 0, 30);
    f["job_timeout_s"] = Number(&TttConfig::job_timeout_s, 1, 86400);
    f["jobs_per_actor"] = Number(&TttConfig::jobs_per_actor, 1, 16);
    f["envs_per_actor"] = Number(&TttConfig::envs_per_actor, 1, 16);
    f["chunk_bytes"] = Number(&TttConfig::chunk_bytes, 1024, 65000);
    f["pace_mb_per_s"] = Number(&TttConfig::pace_mb_per_s, 0.1, 10000);
    f["retransmit_first_s"] = Number(&TttConfig::retransmit_first_s, 0.01, 60);
    f["retransmit_max_s"] = Number(&TttConfig::retransmit_max_s, 0.01, 600);
    f["heartbeat_period_s"] = Number(&TttConfig::heartbeat_period_s, 0.01, 60);
    f["status_period_s"] = Number(&TttConfig::status_period_s, 0.01, 60);
    return f;
  }();
  return fields;
}

std::string Keys() {
  std::string out;
  for (const auto& [k, f] : Fields()) out += (out.empty() ? "" : ", ") + k;
  return out;
}

}  // namespace

TttConfig TttConfig::FromJson(const std::string& text, const std::string& where, TttConfig base) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument(where + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument(where + ": must be a JSON object of keys " + Keys());
  for (const auto& [key, value] : j.items()) {
    auto it = Fields().find(key);
    if (it == Fields().end())
      throw std::invalid_argument(where + ": unknown key '" + key + "' (accepted: " + Keys() + ")");
    try {
      it->second.read(value, &base);
    } catch (const std::exception& e) {
      throw std::invalid_argument(where + ": key '" + key + "': " + e.what() + ", got " + value.dump() +
                                  " (accepts " + it->second.accepts + ")");
    }
  }
  base.Validate();
  return base;
}

TttConfig TttConfig::FromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the configuration file");
  std::stringstream ss;
  ss << in.rdbuf();
  return FromJson(ss.str(), path, TttConfig());
}

std::string TttConfig::ToJson() const {
  json j = json::object();
  for (const auto& [k, f] : Fields()) j[k] = f.write(*this);
  return j.dump(2);
}

std::vector<int> TttConfig::SlotTasks() const {
  if (!tasks.empty()) return tasks;
  std::vector<int> all;
  for (size_t t = 0; t < FindSuite(suite).tasks.size(); ++t) all.push_back(static_cast<int>(t));
  return all;
}

TttConfig::Execution TttConfig::ExecutionFor(int task) const {
  if (execution.empty()) return Execution();
  if (execution.size() == 1) return ParseExecution(execution[0]);
  if (task < 0 || task >= static_cast<int>(execution.size()))
    throw std::invalid_argument("execution has " + std::to_string(execution.size()) + " entries, no entry for task " +
                                std::to_string(task));
  return ParseExecution(execution[task]);
}

std::vector<TttConfig::Execution> TttConfig::ExecutionPerTask() const {
  std::vector<Execution> out;
  bool whole = true;
  const int n = static_cast<int>(FindSuite(suite).tasks.size());
  for (int t = 0; t < n; ++t) {
    out.push_back(ExecutionFor(t));
    whole = whole && out.back().whole();
  }
  if (whole) out.clear();
  return out;
}

std::string TttConfig::ExecutionWords() const {
  std::string words;
  if (!ExecutionPerTask().empty())
    for (const std::string& w : execution) words += (words.empty() ? "" : ",") + w;
  return words;
}

void TttConfig::Validate() const {
  const SuiteSpec* s = &FindSuite(suite);
  if (execution.size() > 1 && execution.size() != s->tasks.size())
    throw std::invalid_argument("execution must have no entry, one (every task) or one per task of " + suite + " (" +
                                std::to_string(s->tasks.size()) + "), got " + std::to_string(execution.size()));
  if (peak_truncate && !ExecutionPerTask().empty())
    throw std::invalid_argument("peak_truncate cuts a rollout at whole chunks: it needs whole-chunk execution "
                                "(\"execution\": [] or [\"off\"])");
  for (int t : tasks)
    if (t < 0 || t >= static_cast<int>(s->tasks.size()))
      throw std::invalid_argument("task index must be in [0, " + std::to_string(s->tasks.size()) + "), got " +
                                  std::to_string(t));
  horizon.Validate();
  if (!synchronous && groups_per_step != 1)
    throw std::invalid_argument("groups_per_step " + std::to_string(groups_per_step) +
                                " needs a synchronous run (\"synchronous\": true); an asynchronous one updates per group");
  if (!synchronous && checkpoint_every != 0)
    throw std::invalid_argument("checkpoint_every " + std::to_string(checkpoint_every) +
                                " keeps the weights at iteration boundaries, which only a synchronous run has "
                                "(\"synchronous\": true)");
  if (gradient_surgery && groups_per_step == 1)
    throw std::invalid_argument("gradient_surgery projects the groups of one step off each other: it needs "
                                "\"groups_per_step\" 0 (all of an iteration's) or at least 2, got 1");
  if (greedy_members >= group)
    throw std::invalid_argument("greedy_members must be less than group (a group needs a sampled member), got " +
                                std::to_string(greedy_members) + " with group " + std::to_string(group));
  if (peak_truncate && !reward_peak)
    throw std::invalid_argument("peak_truncate cuts a rollout at its peak, which only reward_peak rewards: set "
                                "\"reward_peak\": true with it, got reward_peak false");
  if (demo_loss > 0 && demo_data.empty())
    throw std::invalid_argument("demo_loss " + std::to_string(demo_loss) +
                                " anchors the policy to demonstrations: set \"demo_data\" to their HDF5 file (evolve "
                                "demos), got none");
  if (critic_image != 0 && !IsCriticImageSize(critic_image))
    throw std::invalid_argument("critic_image must be 0 (the policy's input size) or divide the 128 px camera frames "
                                "as a multiple of 16 (32, 64 or 128), got " + std::to_string(critic_image));
  if (retransmit_max_s < retransmit_first_s)
    throw std::invalid_argument("retransmit_max_s must be >= retransmit_first_s, got " +
                                std::to_string(retransmit_max_s) + " < " + std::to_string(retransmit_first_s));
  if (deadman_s > 0 && deadman_s < 4 * status_period_s) {
    char why[200];
    std::snprintf(why, sizeof why,
                  "deadman_s must be 0 (off) or at least 4 status periods (%g s: the learner and the coordinator "
                  "republish every %g s), got %g",
                  4 * status_period_s, status_period_s, deadman_s);
    throw std::invalid_argument(why);
  }
}

}  // namespace evolve
