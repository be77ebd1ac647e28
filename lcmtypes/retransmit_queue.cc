#include "lcmtypes/retransmit_queue.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "evolve/ack_t.hpp"
#include "lcmtypes/heartbeat_publisher.h"
#include "lcmtypes/message_auth.h"

namespace evolve {
namespace {
RetransmitQueue::Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<RetransmitQueue::Clock::duration>(std::chrono::duration<double>(s));
}
}  // namespace

RetransmitQueue::RetransmitQueue(RetransmitOptions options) : options_(options) {
  if (options_.first_timeout_s <= 0 || options_.backoff < 1 || options_.max_timeout_s < options_.first_timeout_s)
    throw std::invalid_argument("retransmit timeouts must be > 0 with backoff >= 1 and max >= first, got first " +
                                std::to_string(options_.first_timeout_s) + " backoff " +
                                std::to_string(options_.backoff) + " max " + std::to_string(options_.max_timeout_s));
}

void RetransmitQueue::Add(int64_t seq, std::function<void()> send) {
  send();
  pending_[seq] = Entry{std::move(send), Clock::now() + Seconds(options_.first_timeout_s), options_.first_timeout_s};
}

bool RetransmitQueue::Ack(int64_t seq) { return pending_.erase(seq) > 0; }

void RetransmitQueue::Poll(Clock::time_point now) {
  for (auto& [seq, e] : pending_) {
    if (now < e.due) continue;
    e.send();
    ++retransmissions_;
    e.wait_s = std::min(options_.max_timeout_s, e.wait_s * options_.backoff);
    e.due = now + Seconds(e.wait_s);
  }
}

void PublishAck(lcm::LCM* lcm, const std::string& channel, const std::string& run_id, const std::string& sender,
                const std::string& target, int64_t seq) {
  ack_t a{};
  a.utime = NowMicros();
  a.run_id = run_id;
  a.sender = sender;
  a.target = target;
  a.seq = seq;
  PublishSigned(lcm, channel, a);
}

}  // namespace evolve
