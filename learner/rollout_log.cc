#include "learner/rollout_log.h"

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

namespace evolve {
namespace {

// The value of one lower-case hex digit, or -1.
int Nibble(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

RolloutLog::RolloutLog(std::string path) : path_(std::move(path)) {
  if (path_.empty()) return;
  file_ = std::fopen(path_.c_str(), "a");
  if (!file_) std::fprintf(stderr, "rollout log: cannot open %s; the run will not be auditable\n", path_.c_str());
}

RolloutLog::~RolloutLog() {
  if (file_) std::fclose(file_);
}

std::string RolloutLog::Format(const RolloutLogEntry& e) {
  static const char* kHex = "0123456789abcdef";
  std::string actions;
  actions.reserve(2 * e.action_tokens.size());
  for (int t : e.action_tokens) {
    actions.push_back(kHex[(t >> 4) & 15]);
    actions.push_back(kHex[t & 15]);
  }
  const nlohmann::json j = {{"job_id", e.job_id}, {"group_id", e.group_id}, {"member", e.member}, {"suite", e.suite},
                            {"task", e.task}, {"init_seed", e.init_seed}, {"weight_version", e.weight_version},
                            {"learner_version", e.learner_version}, {"temperature", e.temperature},
                            {"reward", e.reward}, {"reward_mode", e.reward_mode}, {"critic_calls", e.critic_calls},
                            {"steps", e.steps}, {"unstable", e.unstable}, {"clamped_actions", e.clamped_actions},
                            {"unsafe", e.unsafe}, {"actions", actions}};
  return j.dump();
}

bool RolloutLog::Parse(const std::string& line, RolloutLogEntry* e, std::string* error) {
  const auto j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    *error = "not a JSON object";
    return false;
  }
  try {
    e->job_id = j.at("job_id").get<int64_t>();
    e->group_id = j.at("group_id").get<int64_t>();
    e->member = j.at("member").get<int>();
    e->suite = j.at("suite").get<std::string>();
    e->task = j.at("task").get<int>();
    e->init_seed = j.at("init_seed").get<int64_t>();
    e->weight_version = j.at("weight_version").get<int64_t>();
    e->learner_version = j.at("learner_version").get<int64_t>();
    e->temperature = j.at("temperature").get<float>();
    e->reward = j.at("reward").get<double>();
    e->reward_mode = j.at("reward_mode").get<std::string>();
    e->critic_calls = j.at("critic_calls").get<int>();
    e->steps = j.at("steps").get<int>();
    e->unstable = j.at("unstable").get<bool>();
    e->clamped_actions = j.value("clamped_actions", -1);
    e->unsafe = j.value("unsafe", false);
    const std::string hex = j.at("actions").get<std::string>();
    if (hex.size() % 2) {
      *error = "actions has an odd number of hex digits (" + std::to_string(hex.size()) + ")";
      return false;
    }
    e->action_tokens.clear();
    for (size_t i = 0; i < hex.size(); i += 2) {
      const int hi = Nibble(hex[i]), lo = Nibble(hex[i + 1]);
      if (hi < 0 || lo < 0) {
        *error = "actions holds a character that is not a hex digit at " + std::to_string(i);
        return false;
      }
      e->action_tokens.push_back(hi * 16 + lo);
    }
  } catch (const nlohmann::json::exception& ex) {
    *error = std::string("missing or mistyped field: ") + ex.what();
    return false;
  }
  return true;
}

void RolloutLog::Append(const RolloutLogEntry& entry) {
  if (!file_) return;
  const std::string line = Format(entry) + "\n";
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0) {
    if (failed_++ == 0) std::fprintf(stderr, "rollout log: write to %s failed; later rollouts are not auditable\n", path_.c_str());
    return;
  }
  ++written_;
}

bool RolloutLog::Read(const std::string& path, std::vector<RolloutLogEntry>* entries, int* torn, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open (was the run made by this version of evolve ttt?)";
    return false;
  }
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  *torn = 0;
  std::map<int64_t, size_t> where;
  entries->clear();
  size_t start = 0;
  int line_no = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    ++line_no;
    if (end == std::string::npos) {  // no newline: the last write was cut off
      ++*torn;
      break;
    }
    RolloutLogEntry e;
    std::string why;
    if (!Parse(text.substr(start, end - start), &e, &why)) {
      *error = path + ":" + std::to_string(line_no) + ": " + why;
      return false;
    }
    auto [it, fresh] = where.emplace(e.job_id, entries->size());
    if (fresh) entries->push_back(std::move(e));
    else (*entries)[it->second] = std::move(e);
    start = end + 1;
  }
  return true;
}

}  // namespace evolve
