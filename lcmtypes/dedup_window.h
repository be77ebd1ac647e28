#pragma once
/// @file
/// DedupWindow: remembers the last `capacity` keys seen (sender and sequence number, job
/// ids) so that a retransmitted or relayed duplicate is recognised and ignored. Older keys
/// are forgotten first in, first out. Not thread-safe.

#include <cstddef>
#include <deque>
#include <set>

namespace evolve {

template <typename Key>
class DedupWindow {
 public:
  explicit DedupWindow(size_t capacity = 4096) : capacity_(capacity) {}
  /// True the first time `key` is seen (and remembers it); false for a duplicate.
  bool Insert(const Key& key) {
    if (!seen_.insert(key).second) return false;
    order_.push_back(key);
    if (order_.size() > capacity_) {
      seen_.erase(order_.front());
      order_.pop_front();
    }
    return true;
  }
  bool Contains(const Key& key) const { return seen_.count(key) > 0; }
  size_t size() const { return seen_.size(); }

 private:
  size_t capacity_;
  std::set<Key> seen_;
  std::deque<Key> order_;
};

}  // namespace evolve
