#pragma once
/// @file
/// ResendCoalescer: turns many requests for missing chunks of one payload version into at
/// most one re-broadcast of their union per interval, however many receivers ask: the
/// first pending request opens a gathering window of one interval, and what arrives within
/// it is answered together when it closes (and not sooner than an interval after the
/// previous (re-)broadcast), so that
/// 50 actors that each lost a chunk of a weight set cause one resend, not 50 (a resend
/// storm on a lossy network makes the loss worse). A request for an older version is a
/// request for the whole newest one (only the newest is kept). Pure logic with an explicit
/// clock; not thread-safe (the learner's handler thread owns it).

#include <chrono>
#include <cstdint>
#include <set>
#include <vector>

namespace evolve {

class ResendCoalescer {
 public:
  using Clock = std::chrono::steady_clock;
  /// `interval_s`: the least time between two re-broadcasts of one version.
  explicit ResendCoalescer(double interval_s = 0.1)
      : interval_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(interval_s))) {}
  /// A new version was broadcast whole: what was pending for older ones is void, and the
  /// interval starts now (the broadcast itself just sent every chunk).
  void NewVersion(int64_t version, int num_chunks, Clock::time_point now);
  /// A request for `version`'s chunks `missing` (out-of-range indices are ignored; an empty
  /// list or another version asks for every chunk of the newest).
  void Request(int64_t version, const std::vector<int>& missing, Clock::time_point now);
  /// When something is pending and the interval since the last (re-)broadcast has passed:
  /// the chunk indices to send (sorted, each once), and the interval restarts. Else false.
  bool Due(Clock::time_point now, std::vector<int>* indices);
  long requests() const { return requests_; }
  long rebroadcasts() const { return rebroadcasts_; }

 private:
  Clock::duration interval_;
  int64_t version_ = -1;
  int num_chunks_ = 0;
  Clock::time_point last_{}, first_pending_{};
  std::set<int> pending_;
  long requests_ = 0, rebroadcasts_ = 0;
};

}  // namespace evolve
