#pragma once
/// @file
/// PacedSender: publishes chunked payloads at a bounded rate on a thread of its own, so
/// that the thread that handles LCM messages never sleeps for pacing. Jobs run in the order
/// given; each is a channel, an immutable chunk list (shared, so the owner may replace its
/// own list meanwhile) and the indices to send (empty: all). lcm-cpp's publish is
/// thread-safe. Enqueue from any thread; the destructor sends what is queued, then stops.

#include <lcm/lcm-cpp.hpp>

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "evolve/chunk_t.hpp"

namespace evolve {

class PacedSender {
 public:
  /// `lcm` must outlive the sender. `bytes_per_s` paces every job (0: unpaced).
  PacedSender(lcm::LCM* lcm, double bytes_per_s);
  ~PacedSender();
  PacedSender(const PacedSender&) = delete;
  PacedSender& operator=(const PacedSender&) = delete;

  void Enqueue(const std::string& channel, std::shared_ptr<const std::vector<chunk_t>> chunks,
               std::vector<int> indices = {});
  /// Chunks published so far.
  long chunks_sent() const;
  /// Blocks until every job queued so far has been sent.
  void Flush();

 private:
  struct Job {
    std::string channel;
    std::shared_ptr<const std::vector<chunk_t>> chunks;
    std::vector<int> indices;
  };
  void Loop();
  lcm::LCM* lcm_;
  double bytes_per_s_;
  mutable std::mutex mu_;
  std::condition_variable cv_, idle_cv_;
  std::deque<Job> jobs_;
  bool stop_ = false, busy_ = false;
  long sent_ = 0;
  std::thread thread_;
};

}  // namespace evolve
