#include "coordinator/experiment_spec.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include <iterator>
#include <set>
#include <sstream>

#include "actor/frame_recorder.h"

namespace evolve {

std::string ExperimentCell::Id() const {
  std::string id = suite;
  if (sft_suite != suite) id += "_from_" + sft_suite;
  id += "_" + std::to_string(demos_per_task) + "demo_" + reward;
  if (critic_suite != sft_suite) id += "_critic_" + critic_suite;
  if (!horizon_stages) id += "_fullhorizon";
  return id + "_s" + std::to_string(seed);
}

int ExperimentSpec::RecordPerTask(const ExperimentCell& c) const {
  if (record_per_task > 0) return std::max(record_per_task, c.demos_per_task);
  return c.demos_per_task == 1 ? 10 : c.demos_per_task;
}

namespace {

const char* const kSuites[] = {"spatial", "object", "goal", "long"};

ExperimentCell Cell(const std::string& row, const std::string& suite, int demos, const std::string& reward, int seed,
                    bool stages = true, const std::string& sft_suite = "") {
  ExperimentCell c;
  c.row = row;
  c.suite = suite;
  c.sft_suite = sft_suite.empty() ? suite : sft_suite;
  c.critic_suite = c.sft_suite;
  c.demos_per_task = demos;
  c.reward = reward;
  c.horizon_stages = stages;
  c.seed = seed;
  return c;
}

ExperimentSpec Named(const std::string& name, const std::string& title) {
  ExperimentSpec e;
  e.name = name;
  e.title = title;
  return e;
}

constexpr int kSeeds = 3;

// One row per suite, kSeeds TTT seeds each; `paper` in kSuites' order (empty: none).
ExperimentSpec PerSuite(const std::string& name, const std::string& title, const std::string& row, int demos,
                        const std::string& reward, const std::vector<std::string>& paper) {
  ExperimentSpec e = Named(name, title);
  for (size_t i = 0; i < std::size(kSuites); ++i) {
    for (int k = 0; k < kSeeds; ++k) e.cells.push_back(Cell(row, kSuites[i], demos, reward, k));
    if (i < paper.size()) e.paper[row + "|" + kSuites[i]] = paper[i];
  }
  return e;
}

std::vector<ExperimentSpec> MakeBuiltins() {
  std::vector<ExperimentSpec> all;
  const int seeds = kSeeds;
  all.push_back(PerSuite("sft50", "50 demonstrations per task: SFT against SFT + TTT", "SFT + TTT", 50, "interval",
                         {"91.3 -> 95.4", "90.1 -> 97.4", "89.8 -> 95.8", "85.8 -> 94.4"}));
  all.push_back(PerSuite("oneshot", "1 demonstration per task: SFT against SFT + TTT", "SFT + TTT", 1, "interval",
                         {"65.1 -> 73.4", "40.1 -> 70.0", "57.2 -> 64.7", "15.1 -> 37.1"}));
  {
    ExperimentSpec e = Named("crosstask", "SFT on long only, TTT on object with a critic that never saw object");
    for (int k = 0; k < seeds; ++k) e.cells.push_back(Cell("long -> object", "object", 50, "interval", k, true, "long"));
    e.paper = {{"long -> object|object", "0 -> 20.8"}};
    all.push_back(e);
  }
  {
    ExperimentSpec e = Named("sampling", "Progress strategies on long: critic calls, F1 on the validation set, success after TTT");
    for (const char* r : {"vanilla", "uniform-4", "uniform-8", "interval"})
      for (int k = 0; k < seeds; ++k) e.cells.push_back(Cell(r, "long", 50, r, k));
    e.paper = {{"vanilla|long", "32 calls, F 0.04, 88.3"}, {"uniform-4|long", "96 calls, F 0.09, 90.1"},
               {"uniform-8|long", "224 calls, F 0.17, 89.3"}, {"interval|long", "32 calls, F 0.20, 91.3"}};
    e.critic_eval = true;
    all.push_back(e);
  }
  {
    ExperimentSpec e = Named("horizon", "Reward and horizon on long: binary, dense, dense + progressive horizon");
    for (int k = 0; k < seeds; ++k) {
      e.cells.push_back(Cell("binary", "long", 50, "binary", k, false));
      e.cells.push_back(Cell("dense", "long", 50, "interval", k, false));
      e.cells.push_back(Cell("dense + progressive horizon", "long", 50, "interval", k, true));
    }
    e.paper = {{"binary|long", "87.7"}, {"dense|long", "91.3"}, {"dense + progressive horizon|long", "94.4"}};
    all.push_back(e);
  }
  all.push_back(PerSuite("oracle", "1 demonstration per task with the oracle reward: the upper bound",
                         "SFT + TTT (oracle)", 1, "oracle", {}));
  return all;
}

bool IsSuite(const std::string& s) {
  for (const char* x : kSuites)
    if (s == x) return true;
  return false;
}

}  // namespace

const std::vector<ExperimentSpec>& BuiltinExperiments() {
  static const std::vector<ExperimentSpec> all = MakeBuiltins();
  return all;
}

bool ParseSeedList(const std::string& text, std::vector<int>* seeds, std::string* error) {
  seeds->clear();
  auto bad = [&] {
    *error = "seed list '" + text + "' does not parse; accepted: comma-separated integers in [0, 999] or a range like 0-2";
    return false;
  };
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t dash = item.find('-');
    try {
      size_t used = 0;
      if (dash == std::string::npos) {
        const int v = std::stoi(item, &used);
        if (used != item.size() || v < 0 || v > 999) return bad();
        seeds->push_back(v);
      } else {
        const int a = std::stoi(item.substr(0, dash), &used);
        if (used != dash) return bad();
        const std::string rest = item.substr(dash + 1);
        const int b = std::stoi(rest, &used);
        if (used != rest.size() || a < 0 || b > 999 || b < a) return bad();
        for (int v = a; v <= b; ++v) seeds->push_back(v);
      }
    } catch (const std::exception&) {
      return bad();
    }
  }
  if (seeds->empty()) return bad();
  return true;
}

bool ParseExperimentSpec(const std::string& text, const std::string& source, ExperimentSpec* spec, std::string* error) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    *error = source + ": not JSON: " + e.what();
    return false;
  }
  auto fail = [&](const std::string& key, const std::string& why) {
    *error = source + ": '" + key + "': " + why;
    return false;
  };
  if (!j.is_object()) return fail("", "expected an object");
  static const std::vector<std::string> keys = {
      "name", "title", "cells", "seeds", "paper", "critic_eval", "record_per_task", "sft_steps", "sft_hidden", "critic_steps",
      "critic_failures_per_task", "critic_members", "critic_policy_rollouts", "critic_policy_success_hold",
      "critic_policy_temperature", "critic_failure_fraction", "critic_mismatch_fraction", "critic_wrong_object", "critic_image", "trials", "actors", "critics", "ttt", "continues"};
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find(keys.begin(), keys.end(), it.key()) != keys.end()) continue;
    std::string accepted;
    for (const auto& k : keys) accepted += (accepted.empty() ? "" : ", ") + k;
    return fail(it.key(), "unknown key; accepted: " + accepted);
  }
  ExperimentSpec s;
  try {
    if (!j.contains("name") || !j["name"].is_string() || j["name"].get<std::string>().empty())
      return fail("name", "a non-empty string is required");
    s.name = j["name"];
    for (char c : s.name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return fail("name", "letters, digits, '_' and '-' only, got '" + s.name + "'");
    s.title = j.value("title", s.name);
    if (j.contains("continues")) {
      if (!j["continues"].is_string() || j["continues"].get<std::string>().empty())
        return fail("continues", "an experiment name is required, got " + j["continues"].dump());
      s.continues = j["continues"];
      for (char c : s.continues)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-')
          return fail("continues", "an experiment name (letters, digits, '_' and '-'), got '" + s.continues + "'");
      if (s.continues == s.name) return fail("continues", "names this experiment itself ('" + s.name + "')");
    }
    auto int_key = [&](const char* key, int lo, int hi, int* out) {
      if (!j.contains(key)) return true;
      if (!j[key].is_number_integer() || j[key].get<int>() < lo || j[key].get<int>() > hi)
        return fail(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] is required, got " + j[key].dump());
      *out = j[key];
      return true;
    };
    if (!int_key("record_per_task", 0, 300, &s.record_per_task) || !int_key("sft_steps", 0, 1000000, &s.sft_steps) ||
        !int_key("sft_hidden", 0, 4096, &s.sft_hidden) ||
        !int_key("critic_steps", 1, 1000000, &s.critic_steps) ||
        !int_key("critic_failures_per_task", -1, 1000, &s.critic_failures_per_task) ||
        !int_key("critic_members", 1, 4, &s.critic_members) ||
        !int_key("critic_policy_rollouts", 0, 1000, &s.critic_policy_rollouts) ||
        !int_key("critic_policy_success_hold", 0, 64, &s.critic_policy_success_hold) ||
        !int_key("trials", 1, 50, &s.trials) || !int_key("actors", 1, 64, &s.actors) || !int_key("critics", 1, 16, &s.critics))
      return false;
    if (s.critic_policy_success_hold > 0 && s.critic_policy_rollouts == 0)
      return fail("critic_policy_success_hold", "holds the policy's successful rollouts, so critic_policy_rollouts > 0 is required, got 0");
    if (j.contains("critic_failure_fraction")) {
      const auto& f = j["critic_failure_fraction"];
      if (!f.is_number() || f.get<double>() < 0 || f.get<double>() > 0.9)
        return fail("critic_failure_fraction", "a number in [0, 0.9] is required, got " + f.dump());
      s.critic_failure_fraction = f;
    }
    if (j.contains("critic_mismatch_fraction")) {
      const auto& m = j["critic_mismatch_fraction"];
      if (!m.is_number() || m.get<double>() < 0 || m.get<double>() > 0.5)
        return fail("critic_mismatch_fraction", "a number in [0, 0.5] is required, got " + m.dump());
      s.critic_mismatch_fraction = m;
      if (s.critic_failure_fraction >= 0 && s.critic_failure_fraction + s.critic_mismatch_fraction >= 0.95)
        return fail("critic_mismatch_fraction", "with critic_failure_fraction " + j["critic_failure_fraction"].dump() +
                                                    " the two must sum below 0.95, got " + m.dump());
    }
    if (j.contains("critic_policy_temperature")) {
      const auto& t = j["critic_policy_temperature"];
      if (!t.is_number() || t.get<double>() < 1e-3 || t.get<double>() > 10)
        return fail("critic_policy_temperature", "a number in (0, 10] is required, got " + t.dump());
      if (s.critic_policy_rollouts == 0)
        return fail("critic_policy_temperature", "samples the policy's rollouts, so critic_policy_rollouts > 0 is required, got 0");
      s.critic_policy_temperature = t;
    }
    s.critic_eval = j.value("critic_eval", false);
    if (j.contains("critic_wrong_object")) {
      if (!j["critic_wrong_object"].is_boolean())
        return fail("critic_wrong_object", "true or false is required, got " + j["critic_wrong_object"].dump());
      s.critic_wrong_object = j["critic_wrong_object"];
    }
    if (j.contains("critic_image")) {
      const auto& i = j["critic_image"];
      if (!i.is_number_integer() || !IsCriticImageSize(i.get<int>()))
        return fail("critic_image", "32, 64 or 128 (pixels; they divide the 128 px camera frames) is required, got " + i.dump());
      s.critic_image = i;
    }
    if (j.contains("ttt")) {
      if (!j["ttt"].is_object()) return fail("ttt", "an object of TTT configuration keys is required");
      s.ttt_overrides = j["ttt"].dump();
    }
    if (j.contains("paper")) {
      if (!j["paper"].is_object()) return fail("paper", "an object of \"row|suite\": text is required");
      for (auto it = j["paper"].begin(); it != j["paper"].end(); ++it) s.paper[it.key()] = it.value().get<std::string>();
    }
    std::vector<int> seeds = {-1};
    if (j.contains("seeds")) {
      if (!j["seeds"].is_string()) return fail("seeds", "a seed list like \"0,1,2\" is required");
      if (!ParseSeedList(j["seeds"], &seeds, error)) return fail("seeds", *error);
    }
    if (!j.contains("cells") || !j["cells"].is_array() || j["cells"].empty()) return fail("cells", "a non-empty array is required");
    std::set<std::string> ids;
    for (size_t i = 0; i < j["cells"].size(); ++i) {
      const auto& c = j["cells"][i];
      const std::string key = "cells[" + std::to_string(i) + "]";
      if (!c.is_object() || !c.contains("suite") || !IsSuite(c["suite"].get<std::string>()))
        return fail(key, "an object with suite spatial, object, goal or long is required, got " + c.dump());
      for (int seed : seeds) {
        ExperimentCell x = Cell(c.value("row", std::string("SFT + TTT")), c["suite"], c.value("demos_per_task", 1),
                                c.value("reward", std::string("interval")), seed >= 0 ? seed : c.value("seed", 0),
                                c.value("horizon_stages", true), c.value("sft_suite", std::string()));
        x.critic_suite = c.value("critic_suite", x.sft_suite);
        if (!IsSuite(x.sft_suite) || !IsSuite(x.critic_suite)) return fail(key, "sft_suite and critic_suite must be suites");
        if (x.demos_per_task < 1 || x.demos_per_task > 300) return fail(key, "demos_per_task must be in [1, 300]");
        if (!ids.insert(x.Id()).second) return fail(key, "cell " + x.Id() + " appears twice");
        s.cells.push_back(x);
      }
    }
  } catch (const nlohmann::json::exception& e) {
    *error = source + ": " + e.what();
    return false;
  }
  *spec = s;
  return true;
}

}  // namespace evolve
