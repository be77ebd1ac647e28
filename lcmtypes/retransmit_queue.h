#pragma once
/// @file
/// RetransmitQueue: what must not be lost (jobs, rollouts) is sent, remembered, and sent
/// again with exponential backoff until the receiver acknowledges its sequence number
/// (DESIGN.md section 3). The caller supplies how to send; the queue decides when. Not
/// thread-safe: one owner thread, which calls Poll() regularly.

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>

namespace evolve {

struct RetransmitOptions {
  double first_timeout_s = 0.5;  ///< wait before the first retransmission
  double backoff = 2.0;          ///< each wait is this times the previous
  double max_timeout_s = 4.0;    ///< longest wait
};

class RetransmitQueue {
 public:
  using Clock = std::chrono::steady_clock;
  explicit RetransmitQueue(RetransmitOptions options = {});

  /// Sends now (calls `send`) and keeps resending until Ack(seq). A seq already pending is
  /// replaced.
  void Add(int64_t seq, std::function<void()> send);
  /// Stops retransmitting `seq`; returns false when it was not pending (a duplicate ack).
  bool Ack(int64_t seq);
  /// Forgets `seq` without an acknowledgement (the message became moot).
  void Drop(int64_t seq) { pending_.erase(seq); }
  /// Resends everything whose wait has passed at `now`.
  void Poll(Clock::time_point now = Clock::now());

  size_t pending() const { return pending_.size(); }
  bool IsPending(int64_t seq) const { return pending_.count(seq) > 0; }
  long retransmissions() const { return retransmissions_; }

 private:
  struct Entry {
    std::function<void()> send;
    Clock::time_point due;
    double wait_s;
  };
  RetransmitOptions options_;
  std::map<int64_t, Entry> pending_;
  long retransmissions_ = 0;
};

/// The receiver's half: acknowledges message `seq` of `target` on `channel` (ack_t).
void PublishAck(lcm::LCM* lcm, const std::string& channel, const std::string& run_id, const std::string& sender,
                const std::string& target, int64_t seq);

}  // namespace evolve
