#pragma once
/// @file
/// ReplayCache: the outcomes of logged rollouts already replayed by the audit, kept in a
/// JSON-lines file beside the run (RUN_DIR/audit_replays.jsonl), so that an audit cut off
/// part way, or the audit of a run continued to more iterations, replays only the rollouts
/// it has not (a 64-iteration long run's audit is about 1,600 CPU-s). Each entry is keyed by
/// the rollout's job id and a digest of everything its replay depends on (suite, task, init
/// seed, steps, whether the safety limits clamp, the action bins): an entry whose digest
/// differs from the logged rollout's is not used, and the rollout is replayed again. The
/// table an audit makes is the same with and without the file (a replay is deterministic).
/// State (the map) and persistence (the file) are both here because the file is append-only.
/// Not thread-safe: Open once, then Find and Append from one thread at a time.

#include <cstdint>
#include <fstream>
#include <map>
#include <string>

#include "actor/rollout_replay.h"
#include "learner/rollout_log.h"

namespace evolve {

class ReplayCache {
 public:
  /// FNV-1a 64 of what the replay of `e` depends on.
  static uint64_t Digest(const RolloutLogEntry& e);

  /// Reads `path` when it exists (no file: an empty cache); a torn last line (an audit
  /// killed while writing) and lines that do not parse are skipped and counted in
  /// skipped(). Then opens it for Append. Returns false with the reason in *error when the
  /// file cannot be read or opened for appending.
  bool Open(const std::string& path, std::string* error);

  /// The stored outcome of `e`, or nullptr when there is none or its digest differs.
  const ReplayOutcome* Find(const RolloutLogEntry& e) const;

  /// Records `out` as the replay of `e`, in memory and as one flushed line of the file.
  void Append(const RolloutLogEntry& e, const ReplayOutcome& out);

  size_t size() const { return entries_.size(); }
  int skipped() const { return skipped_; }

 private:
  struct Entry {
    uint64_t digest = 0;
    ReplayOutcome outcome;
  };
  std::map<int64_t, Entry> entries_;  // by job id
  std::ofstream file_;
  int skipped_ = 0;
};

}  // namespace evolve
