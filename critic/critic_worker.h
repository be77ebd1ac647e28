#pragma once
/// @file
/// CriticWorker: one member of the critic pool. It takes the run's critic requests that
/// name it, gathers them into batches (up to max_batch, or whatever arrived within max_wait
/// of the oldest; by default no wait: whatever is queued when the worker is free, so that
/// requests batch up while it is busy and a lone one is not delayed), scores each batch in
/// one forward pass and answers each request on the run's reply channel. Malformed requests
/// (wrong frame size or shape) are dropped and counted. It publishes heartbeats with its
/// load and counters (requests, batches, mean batch size, latency p50/p99 in ms from
/// arrival to answer, frames encoded and encoding-cache hits). Each distinct frame is
/// encoded once (PairScorer). Driven by Poll() from one thread; the lcm::LCM it is given
/// must outlive it.

#include <lcm/lcm-cpp.hpp>

#include <memory>

#include <chrono>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "critic/ensemble_scorer.h"
#include "critic/pair_scorer.h"
#include "critic/progress_critic.h"
#include "evolve/critic_request_t.hpp"
#include "lcmtypes/heartbeat_publisher.h"
#include "lcmtypes/time_shares.h"

namespace evolve {

struct CriticWorkerOptions {
  int max_batch = 32;
  /// How long the oldest request may wait for others, milliseconds. 0 (the default): none.
  /// 2 ms was the default until it was measured: on two cores with three actors it added
  /// about 2 ms to every check and batched almost nothing (README, "Measured here").
  double max_wait_ms = 0.0;
  double heartbeat_s = 0.5;
  /// Requests held at most; beyond it the newest are shed (counted: "shed"), so a flood
  /// cannot grow the process (each holds two frames, about 48 KB at 64x64).
  int max_queue = 256;
  /// Frame encodings kept (EncodingCache, about 25 KB each at 64x64), so a milestone that
  /// later checks compare against is encoded once; 0 encodes both frames of every pair.
  int encoding_cache = 256;
  /// With several critics: how their answers become one (EnsembleScorer).
  EnsembleRule ensemble;
};

class CriticWorker {
 public:
  CriticWorker(lcm::LCM* lcm, std::string run_id, std::string worker_id, const ProgressCritic& critic,
               const nn::Vec& params, CriticWorkerOptions options);
  /// An ensemble of critics of one architecture (each member's answer combined by
  /// options.ensemble); one member is the constructor above.
  CriticWorker(lcm::LCM* lcm, std::string run_id, std::string worker_id, const std::vector<EnsembleScorer::Member>& members,
               CriticWorkerOptions options);
  /// Handles traffic for up to `timeout_ms`, answering every batch that is due.
  void Poll(int timeout_ms);
  /// Publishes a heartbeat now (Poll does so every heartbeat_s).
  void PublishHeartbeat(const std::string& state = "idle");

  /// Requests, batches, latency percentiles, drops, encodings, and the time shares
  /// ("score": scoring batches; the rest is waiting), as heartbeats carry them.
  std::map<std::string, double> Counters() const;
  long requests() const { return requests_; }
  long batches() const { return batches_; }
  long dropped() const { return dropped_; }
  const std::string& id() const { return id_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Pending {
    critic_request_t msg{};
    Clock::time_point arrived;
  };
  void OnRequest(const critic_request_t& msg);
  void Flush();
  double Percentile(double q) const;

  lcm::LCM* lcm_;
  std::string run_id_, id_, reply_channel_;
  const ProgressCritic& critic_;
  CriticWorkerOptions options_;
  std::deque<Pending> queue_;
  EnsembleScorer scorer_;
  std::vector<float> values_;
  long requests_ = 0, batches_ = 0, dropped_ = 0, shed_ = 0, foreign_ = 0;
  std::shared_ptr<void> subscription_;  // decodes itself: undecodable requests count as dropped
  std::vector<double> latencies_ms_;  // recent, bounded
  HeartbeatPublisher heartbeat_;  // the shared liveness stream, role "critic"
  double busy_s_ = 0;  // scoring seconds since the last heartbeat (its load)
  TimeShares times_;
};

}  // namespace evolve
