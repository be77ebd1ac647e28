#pragma once
/// @file
/// RolloutLog: what an offline audit needs to replay every accepted rollout of a run
/// exactly (issue 16 section 2), one JSON object per line in RUN_DIR/rollouts.jsonl:
///   {"job_id", "group_id", "member", "suite", "task", "init_seed", "weight_version",
///    "learner_version", "temperature", "reward", "reward_mode", "critic_calls", "steps",
///    "unstable", "actions"}
/// "actions" holds the sampled action bins, two hex digits per token, 56 tokens per chunk
/// (kChunk steps of kActionDims bins); the executed actions are VlaPolicy::TokensToActions
/// of them, the first `steps` of them. No images: about 4 KB per rollout. Each line is
/// written whole and flushed, so a crash loses at most the line being written; a reader
/// skips a torn last line. A write that fails (a full disk) is counted and reported once
/// on stderr, never fatal: training goes on. One thread.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace evolve {

/// One rollout of the log.
struct RolloutLogEntry {
  int64_t job_id = 0, group_id = 0;
  int member = 0;
  std::string suite;
  int task = 0;
  int64_t init_seed = 0, weight_version = 0, learner_version = 0;
  float temperature = 0;
  double reward = 0;
  std::string reward_mode;
  int critic_calls = 0, steps = 0;
  bool unstable = false;
  /// Actions the safety limits changed (-1: not recorded, a run from before the limits;
  /// its replay applies none) and whether a limit ended the rollout.
  int clamped_actions = -1;
  bool unsafe = false;
  std::vector<int> action_tokens;  ///< in [0, 256)
};

class RolloutLog {
 public:
  /// Appends to `path` (created if missing). An empty path logs nothing.
  explicit RolloutLog(std::string path);
  ~RolloutLog();
  RolloutLog(const RolloutLog&) = delete;
  RolloutLog& operator=(const RolloutLog&) = delete;
  void Append(const RolloutLogEntry& entry);
  long written() const { return written_; }
  long failed() const { return failed_; }

  /// One line of the log as text (no newline).
  static std::string Format(const RolloutLogEntry& entry);
  /// Parses one line; returns false and sets `*error` (what is missing or malformed).
  static bool Parse(const std::string& line, RolloutLogEntry* entry, std::string* error);
  /// Reads every whole line of `path`; a later line with the job id of an earlier one
  /// replaces it (a resumed run may accept a rollout again). A torn last line is skipped
  /// and counted in `*torn`. Returns false and sets `*error` naming the file and line.
  static bool Read(const std::string& path, std::vector<RolloutLogEntry>* entries, int* torn, std::string* error);

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  long written_ = 0, failed_ = 0;
};

}  // namespace evolve
