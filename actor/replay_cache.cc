#include "actor/replay_cache.h"

#include <iterator>
#include <nlohmann/json.hpp>

namespace evolve {
namespace {

void Mix(uint64_t* h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    *h ^= p[i];
    *h *= 1099511628211ull;
  }
}

}  // namespace

uint64_t ReplayCache::Digest(const RolloutLogEntry& e) {
  uint64_t h = 14695981039346656037ull;
  Mix(&h, e.suite.data(), e.suite.size());
  const int64_t fields[] = {e.task, e.init_seed, e.steps, e.clamped_actions >= 0 ? 1 : 0,
                            static_cast<int64_t>(e.action_tokens.size())};
  Mix(&h, fields, sizeof fields);
  Mix(&h, e.action_tokens.data(), e.action_tokens.size() * sizeof(int));
  return h;
}

bool ReplayCache::Open(const std::string& path, std::string* error) {
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      text.assign(std::istreambuf_iterator<char>(in), {});
      if (in.bad()) {
        *error = "cannot read " + path;
        return false;
      }
    }
  }
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_object()) {
      ++skipped_;
      continue;
    }
    try {
      Entry e;
      e.digest = j.at("digest").get<uint64_t>();
      e.outcome.success_any = j.at("success_any").get<bool>();
      e.outcome.success_end = j.at("success_end").get<bool>();
      e.outcome.final_progress = j.at("final_progress").get<double>();
      e.outcome.first_success_step = j.at("first_success_step").get<int>();
      e.outcome.steps = j.at("steps").get<int>();
      e.outcome.unstable = j.at("unstable").get<bool>();
      e.outcome.state_hash = j.at("state_hash").get<uint64_t>();
      entries_[j.at("job").get<int64_t>()] = e;
    } catch (const nlohmann::json::exception&) {
      ++skipped_;
    }
  }
  file_.open(path, std::ios::app);
  if (!file_) {
    *error = "cannot open " + path + " for appending";
    return false;
  }
  // A line torn by a kill would join the next one: start on a line of its own.
  if (!text.empty() && text.back() != '\n') file_ << "\n";
  file_.flush();
  return true;
}

const ReplayOutcome* ReplayCache::Find(const RolloutLogEntry& e) const {
  auto it = entries_.find(e.job_id);
  if (it == entries_.end() || it->second.digest != Digest(e)) return nullptr;
  return &it->second.outcome;
}

void ReplayCache::Append(const RolloutLogEntry& e, const ReplayOutcome& out) {
  const uint64_t digest = Digest(e);
  entries_[e.job_id] = {digest, out};
  if (!file_) return;
  const nlohmann::json j = {{"job", e.job_id},
                            {"digest", digest},
                            {"success_any", out.success_any},
                            {"success_end", out.success_end},
                            {"final_progress", out.final_progress},
                            {"first_success_step", out.first_success_step},
                            {"steps", out.steps},
                            {"unstable", out.unstable},
                            {"state_hash", out.state_hash}};
  file_ << j.dump() << "\n";
  file_.flush();
}

}  // namespace evolve
