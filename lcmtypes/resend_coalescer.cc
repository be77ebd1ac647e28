#include "lcmtypes/resend_coalescer.h"

namespace evolve {

void ResendCoalescer::NewVersion(int64_t version, int num_chunks, Clock::time_point now) {
  version_ = version;
  num_chunks_ = num_chunks;
  pending_.clear();
  last_ = now;
}

void ResendCoalescer::Request(int64_t version, const std::vector<int>& missing, Clock::time_point now) {
  ++requests_;
  if (version_ < 0) return;
  if (pending_.empty()) first_pending_ = now;
  if (version != version_ || missing.empty()) {
    for (int i = 0; i < num_chunks_; ++i) pending_.insert(i);
    return;
  }
  for (int i : missing)
    if (i >= 0 && i < num_chunks_) pending_.insert(i);
}

bool ResendCoalescer::Due(Clock::time_point now, std::vector<int>* indices) {
  if (pending_.empty() || now - last_ < interval_ || now - first_pending_ < interval_) return false;
  indices->assign(pending_.begin(), pending_.end());
  pending_.clear();
  last_ = now;
  ++rebroadcasts_;
  return true;
}

}  // namespace evolve
