#pragma once
/// @file
/// ReplayGuard: the freshness check of one subscription. Each sender process has an
/// incarnation (drawn at its start, later starts larger) and a counter that grows with
/// every message it publishes. A message is fresh when its counter is above the highest
/// seen for its incarnation, or below it by less than the window and not seen yet (chunks
/// of one burst may arrive reordered). A message from an incarnation older than the newest
/// seen from the same named sender is stale (a recording of a process that has restarted).
/// Memory is bounded: at most `max_streams` incarnations, the oldest forgotten first.
/// Not thread-safe: one per subscription, used on its handler's thread.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace evolve {

class ReplayGuard {
 public:
  enum class Verdict { kFresh, kReplay, kStaleIncarnation };
  explicit ReplayGuard(uint64_t window = 4096, size_t max_streams = 1024);
  /// Checks and, when fresh, records (incarnation, counter). `sender` may be "" for
  /// message types that name none (then only the counter rule applies).
  Verdict Check(const std::string& sender, uint64_t incarnation, uint64_t counter);

 private:
  struct Stream {
    uint64_t top = 0;             ///< highest counter seen
    std::vector<uint64_t> seen;   ///< bit i: counter top - i seen, i < window
  };
  bool Seen(const Stream& s, uint64_t counter) const;
  uint64_t window_;
  size_t max_streams_;
  std::map<uint64_t, Stream> streams_;            ///< by incarnation
  std::map<std::string, uint64_t> newest_;        ///< sender -> newest incarnation seen
};

}  // namespace evolve
