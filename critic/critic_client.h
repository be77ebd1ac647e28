#pragma once
/// @file
/// CriticClient: how an actor asks the critic pool. It learns the live workers from their
/// heartbeats, spreads requests over them round-robin (or sends every request of one
/// rollout to the same worker, whose encoding cache then holds its milestones: an
/// `affinity` key), and when a worker does not answer
/// within the timeout it sends the request again to another live worker, so a request to a
/// dead worker is answered by another. Driven from one thread; the lcm::LCM it is given
/// must outlive it and must not be handled by another thread meanwhile.

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "evolve/critic_reply_t.hpp"
#include "evolve/heartbeat_t.hpp"

namespace evolve {

struct CriticClientOptions {
  double timeout_ms = 150;        ///< per attempt, before another worker is asked
  int max_attempts = 6;
  double liveness_s = 2.0;        ///< a worker unheard of for this long is dead
  double wait_for_workers_s = 5;  ///< how long Score waits for a first heartbeat
};

/// Thrown by CriticClient::Score when its interrupt says so (an emergency stop).
struct ScoreInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class CriticClient {
 public:
  CriticClient(lcm::LCM* lcm, std::string run_id, std::string sender, CriticClientOptions options = {});

  /// One pair of frames: each points at agentview (s x s x 3) then eye_in_hand
  /// (s x s x 3), contiguous (6 s s bytes).
  struct Pair {
    const uint8_t* a;
    const uint8_t* b;
  };
  /// Scores every pair; blocks until all are answered. A non-negative `affinity` (for
  /// example the rollout's job id) sends each first attempt to the live worker it names
  /// (affinity modulo the live workers, in id order), so one rollout's checks meet the
  /// encodings of its milestones; resends go round-robin to the others. Throws
  /// std::runtime_error when no worker is alive or a request stays unanswered after
  /// max_attempts.
  std::vector<double> Score(const std::vector<Pair>& pairs, int image, const std::string& instruction,
                            int64_t affinity = -1);

  /// Asked while Score waits (after each LCM wake-up); true abandons the call with
  /// ScoreInterrupted naming `reason`. Empty: never.
  void set_interrupt(std::function<bool()> interrupt, std::string reason) {
    interrupt_ = std::move(interrupt);
    interrupt_reason_ = std::move(reason);
  }

  /// Workers heard from within liveness_s.
  std::vector<std::string> LiveWorkers() const;
  /// Worker that answered each request of the last Score call.
  const std::vector<std::string>& last_answered_by() const { return answered_by_; }
  long resends() const { return resends_; }

 private:
  using Clock = std::chrono::steady_clock;
  void OnHeartbeat(const heartbeat_t& msg);
  void OnReply(const critic_reply_t& msg);

  lcm::LCM* lcm_;
  std::string run_id_, sender_, request_channel_;
  CriticClientOptions options_;
  std::map<std::string, Clock::time_point> workers_;
  std::map<int64_t, std::pair<double, std::string>> replies_;
  int64_t next_id_ = 0;
  size_t round_robin_ = 0;
  long resends_ = 0;
  std::vector<std::string> answered_by_;
  std::vector<std::shared_ptr<void>> subscriptions_;  // decoding ones, counting malformed messages
  long malformed_ = 0;
  std::function<bool()> interrupt_;
  std::string interrupt_reason_;
};

}  // namespace evolve
