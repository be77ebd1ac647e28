#include "lcmtypes/replay_guard.h"

namespace evolve {

ReplayGuard::ReplayGuard(uint64_t window, size_t max_streams) : window_(window), max_streams_(max_streams) {}

bool ReplayGuard::Seen(const Stream& s, uint64_t counter) const {
  const uint64_t back = s.top - counter;
  return (s.seen[back / 64] >> (back % 64)) & 1u;
}

ReplayGuard::Verdict ReplayGuard::Check(const std::string& sender, uint64_t incarnation, uint64_t counter) {
  if (!sender.empty()) {
    auto n = newest_.find(sender);
    if (n != newest_.end() && incarnation < n->second) return Verdict::kStaleIncarnation;
    if (n == newest_.end()) {
      if (newest_.size() >= max_streams_) newest_.erase(newest_.begin());
      newest_[sender] = incarnation;
    } else {
      n->second = incarnation;
    }
  }
  auto it = streams_.find(incarnation);
  if (it == streams_.end()) {
    if (streams_.size() >= max_streams_) streams_.erase(streams_.begin());  // the oldest incarnation
    Stream s;
    s.top = counter;
    s.seen.assign((window_ + 63) / 64, 0);
    s.seen[0] = 1;
    streams_.emplace(incarnation, std::move(s));
    return Verdict::kFresh;
  }
  Stream& s = it->second;
  if (counter > s.top) {
    const uint64_t shift = counter - s.top;
    if (shift >= window_) {
      std::fill(s.seen.begin(), s.seen.end(), 0);
    } else {  // shift the bitmap by `shift` bits towards older
      const size_t words = s.seen.size(), w = shift / 64, b = shift % 64;
      for (size_t i = words; i-- > 0;) {
        uint64_t v = i >= w ? s.seen[i - w] << b : 0;
        if (b && i >= w + 1) v |= s.seen[i - w - 1] >> (64 - b);
        s.seen[i] = v;
      }
    }
    s.top = counter;
    s.seen[0] |= 1;
    return Verdict::kFresh;
  }
  if (s.top - counter >= window_ || Seen(s, counter)) return Verdict::kReplay;
  const uint64_t back = s.top - counter;
  s.seen[back / 64] |= uint64_t{1} << (back % 64);
  return Verdict::kFresh;
}

}  // namespace evolve
