#include "critic/encoding_cache.h"

#include <cstring>
#include <functional>
#include <stdexcept>
#include <string_view>

namespace evolve {

EncodingCache::EncodingCache(int capacity) : capacity_(capacity) {
  if (capacity < 0) throw std::invalid_argument("EncodingCache: capacity must be >= 0, got " + std::to_string(capacity));
}

uint64_t EncodingCache::Key(const uint8_t* frame, int frame_size, const std::string& instruction) {
  const uint64_t f = std::hash<std::string_view>{}(std::string_view(reinterpret_cast<const char*>(frame), frame_size));
  const uint64_t i = std::hash<std::string_view>{}(instruction);
  return f ^ (i + 0x9e3779b97f4a7c15ULL + (f << 6) + (f >> 2));
}

EncodingCache::List::iterator EncodingCache::Lookup(uint64_t key, const uint8_t* frame, int frame_size,
                                                    const std::string& instruction) {
  auto [lo, hi] = index_.equal_range(key);
  for (auto it = lo; it != hi; ++it) {
    const Entry& e = *it->second;
    if (static_cast<int>(e.frame.size()) == frame_size && e.instruction == instruction &&
        std::memcmp(e.frame.data(), frame, frame_size) == 0)
      return it->second;
  }
  return entries_.end();
}

const std::vector<float>* EncodingCache::Find(const uint8_t* frame, int frame_size, const std::string& instruction) {
  auto it = capacity_ > 0 ? Lookup(Key(frame, frame_size, instruction), frame, frame_size, instruction) : entries_.end();
  if (it == entries_.end()) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  entries_.splice(entries_.begin(), entries_, it);  // most recently used
  return &it->encoding;
}

void EncodingCache::Insert(const uint8_t* frame, int frame_size, const std::string& instruction,
                           std::vector<float> encoding) {
  if (capacity_ == 0) return;
  const uint64_t key = Key(frame, frame_size, instruction);
  auto it = Lookup(key, frame, frame_size, instruction);
  if (it != entries_.end()) {
    it->encoding = std::move(encoding);
    entries_.splice(entries_.begin(), entries_, it);
    return;
  }
  if (static_cast<int>(entries_.size()) >= capacity_) {
    const Entry& old = entries_.back();
    auto [lo, hi] = index_.equal_range(old.key);
    for (auto j = lo; j != hi; ++j)
      if (j->second == std::prev(entries_.end())) {
        index_.erase(j);
        break;
      }
    entries_.pop_back();
    ++evictions_;
  }
  entries_.push_front(Entry{key, instruction, std::vector<uint8_t>(frame, frame + frame_size), std::move(encoding)});
  index_.emplace(key, entries_.begin());
}

}  // namespace evolve
