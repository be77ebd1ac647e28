#include "critic/critic_worker.h"

#include <stdexcept>

#include <algorithm>
#include <cmath>

#include "evolve/critic_reply_t.hpp"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/typed_subscription.h"

namespace evolve {
namespace {
constexpr size_t kLatencyWindow = 4096;
}  // namespace

CriticWorker::CriticWorker(lcm::LCM* lcm, std::string run_id, std::string worker_id, const ProgressCritic& critic,
                           const nn::Vec& params, CriticWorkerOptions options)
    : CriticWorker(lcm, std::move(run_id), std::move(worker_id), {{&critic, &params}}, options) {}

CriticWorker::CriticWorker(lcm::LCM* lcm, std::string run_id, std::string worker_id,
                           const std::vector<EnsembleScorer::Member>& members, CriticWorkerOptions options)
    : lcm_(lcm), run_id_(std::move(run_id)), id_(std::move(worker_id)),
      critic_(*(members.empty() ? throw std::invalid_argument("a critic worker needs a critic") : members[0].critic)),
      options_(options), scorer_(members, options.ensemble, options.encoding_cache),
      heartbeat_(lcm, run_id_, "critic", id_, options.heartbeat_s) {
  reply_channel_ = RunChannel(run_id_, "CRITIC_REP");
  subscription_ = std::make_unique<TypedSubscription<critic_request_t>>(
      lcm_, RunChannel(run_id_, "CRITIC_REQ"), [this](const critic_request_t& m) { OnRequest(m); },
      &dropped_, RunScope{run_id_, &foreign_});
}

void CriticWorker::OnRequest(const critic_request_t& m) {
  if (m.worker != id_) return;  // addressed to another worker of the pool
  const int s = critic_.config().image;
  if (m.height != s || m.width != s || m.channels != 6 ||
      m.frame_size != s * s * 6 || static_cast<int>(m.frame_a.size()) != m.frame_size ||
      static_cast<int>(m.frame_b.size()) != m.frame_size) {
    ++dropped_;
    return;
  }
  if (static_cast<int>(queue_.size()) >= options_.max_queue) {
    ++shed_;  // the client resends, to this or another worker
    return;
  }
  queue_.push_back({m, Clock::now()});
}

void CriticWorker::Flush() {
  const int n = std::min<int>(options_.max_batch, static_cast<int>(queue_.size()));
  if (n == 0) return;
  const auto start = Clock::now();
  std::vector<PairScorer::Pair> pairs(n);
  for (int i = 0; i < n; ++i) {
    const critic_request_t& m = queue_[i].msg;
    pairs[i] = {m.frame_a.data(), m.frame_b.data(), &m.instruction};
  }
  {
    auto t = times_.Measure("score");
    scorer_.Score(pairs, &values_);
  }
  for (int i = 0; i < n; ++i) {
    const critic_request_t& m = queue_[i].msg;
    critic_reply_t r{};
    r.utime = NowMicros();
    r.run_id = run_id_;
    r.worker = id_;
    r.target = m.sender;
    r.request_id = m.request_id;
    r.progress = values_[i];
    r.batch_size = n;
    PublishSigned(lcm_, reply_channel_, r);
    latencies_ms_.push_back(std::chrono::duration<double, std::milli>(Clock::now() - queue_[i].arrived).count());
  }
  if (latencies_ms_.size() > kLatencyWindow) latencies_ms_.erase(latencies_ms_.begin(), latencies_ms_.end() - kLatencyWindow);
  queue_.erase(queue_.begin(), queue_.begin() + n);
  requests_ += n;
  ++batches_;
  busy_s_ += std::chrono::duration<double>(Clock::now() - start).count();
}

double CriticWorker::Percentile(double q) const {
  if (latencies_ms_.empty()) return 0.0;
  std::vector<double> v = latencies_ms_;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

void CriticWorker::PublishHeartbeat(const std::string& state) {
  const float load = static_cast<float>(std::min(1.0, busy_s_ / std::max(1e-3, options_.heartbeat_s)));
  busy_s_ = 0;
  heartbeat_.Maybe(state, -1, load, Counters(), /*force=*/true);
}

std::map<std::string, double> CriticWorker::Counters() const {
  std::map<std::string, double> c = {
      {"requests", static_cast<double>(requests_)},
      {"batches", static_cast<double>(batches_)},
      {"mean_batch_size", batches_ ? static_cast<double>(requests_) / batches_ : 0.0},
      {"latency_p50_ms", Percentile(0.5)},
      {"latency_p99_ms", Percentile(0.99)},
      {"dropped_malformed", static_cast<double>(dropped_)},
      {"dropped_foreign_run", static_cast<double>(foreign_)},
      {"dropped_unauthenticated", static_cast<double>(MessageAuth::rejected())},
      {"dropped_replay", static_cast<double>(MessageAuth::replays())},
      {"queue", static_cast<double>(queue_.size())},
      {"shed", static_cast<double>(shed_)},
      {"frames_encoded", static_cast<double>(scorer_.frames_encoded())},
      {"encoding_cache_hits", static_cast<double>(scorer_.cache_hits())},
      {"ensemble_members", static_cast<double>(scorer_.size())}};
  times_.AddCounters(&c);
  return c;
}

void CriticWorker::Poll(int timeout_ms) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    const auto now = Clock::now();
    if (heartbeat_.Due()) PublishHeartbeat(queue_.empty() ? "idle" : "busy");
    // A batch is due when full, or when its oldest request has waited max_wait.
    const bool due = !queue_.empty() &&
                     (static_cast<int>(queue_.size()) >= options_.max_batch ||
                      std::chrono::duration<double, std::milli>(now - queue_.front().arrived).count() >= options_.max_wait_ms);
    if (due) {
      Flush();
      continue;
    }
    if (now >= deadline) return;
    double wait_ms = std::chrono::duration<double, std::milli>(deadline - now).count();
    if (!queue_.empty()) {
      wait_ms = std::min(wait_ms, options_.max_wait_ms -
                                      std::chrono::duration<double, std::milli>(now - queue_.front().arrived).count());
    }
    // Rounded up: a wait of less than a millisecond sleeps in LCM (woken by the next
    // message) instead of spinning on a zero timeout.
    lcm_->handleTimeout(std::max(0, static_cast<int>(std::ceil(wait_ms))));
    // Drain whatever else is already waiting without blocking.
    while (lcm_->handleTimeout(0) > 0) {
    }
  }
}

}  // namespace evolve
