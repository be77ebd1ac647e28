#include "lcmtypes/chunking.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "lcmtypes/message_auth.h"

namespace evolve {

uint64_t Fnv1a64(const uint8_t* data, size_t n) {
  uint64_t h = 14695981039346656037ull;  // the FNV-1a 64 offset basis
  for (size_t i = 0; i < n; ++i) h = (h ^ data[i]) * 1099511628211ull;
  return h;
}

std::vector<chunk_t> SplitIntoChunks(const ChunkHeader& header, const std::vector<uint8_t>& payload, int chunk_bytes) {
  if (chunk_bytes < 1) throw std::invalid_argument("chunk_bytes must be >= 1, got " + std::to_string(chunk_bytes));
  const int64_t total = static_cast<int64_t>(payload.size());
  const int count = static_cast<int>(std::max<int64_t>(1, (total + chunk_bytes - 1) / chunk_bytes));
  const int64_t checksum = static_cast<int64_t>(Fnv1a64(payload.data(), payload.size()));
  const int64_t now =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  std::vector<chunk_t> out(count);
  for (int i = 0; i < count; ++i) {
    chunk_t& c = out[i];
    c.utime = now;
    c.run_id = header.run_id;
    c.sender = header.sender;
    c.seq = header.seq;
    c.kind = header.kind;
    c.object_id = header.object_id;
    c.index = i;
    c.count = count;
    c.total_size = total;
    c.checksum = checksum;
    const int64_t lo = static_cast<int64_t>(i) * chunk_bytes;
    const int64_t hi = std::min<int64_t>(total, lo + chunk_bytes);
    c.size = static_cast<int32_t>(hi - lo);
    c.data.assign(payload.begin() + lo, payload.begin() + hi);
  }
  return out;
}

size_t PublishChunks(lcm::LCM* lcm, const std::string& channel, const std::vector<chunk_t>& chunks,
                     const std::vector<int>& indices, double bytes_per_s) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  size_t sent = 0;
  auto publish = [&](const chunk_t& c) {
    if (bytes_per_s > 0 && sent > 0) {
      const auto due = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(sent / bytes_per_s));
      std::this_thread::sleep_until(due);
    }
    PublishSigned(lcm, channel, c);  // signed at each send: a resend is a fresh message
    sent += c.data.size() + 128;
  };
  if (indices.empty()) {
    for (const auto& c : chunks) publish(c);
  } else {
    for (int i : indices)
      if (i >= 0 && i < static_cast<int>(chunks.size())) publish(chunks[i]);
  }
  return sent;
}

ChunkAssembler::ChunkAssembler(size_t max_partial, int64_t max_bytes) : max_partial_(max_partial), max_bytes_(max_bytes) {}

ChunkAssembler::Result ChunkAssembler::Add(const chunk_t& c, std::vector<uint8_t>* payload) {
  // Every chunk but a lone empty one carries at least a byte, so count <= total_size; and
  // what is kept is what arrived, never what a header claims (a stranger's chunk cannot
  // make this process allocate).
  if (c.count < 1 || c.index < 0 || c.index >= c.count || c.total_size < 0 || c.total_size > max_bytes_ ||
      c.count > std::max<int64_t>(1, c.total_size) || c.size != static_cast<int32_t>(c.data.size()) ||
      c.size > c.total_size) {
    ++rejected_;
    return Result::kRejected;
  }
  const Key key{c.sender, c.kind, c.object_id};
  auto it = partial_.find(key);
  if (it != partial_.end() && (it->second.count != c.count || it->second.total_size != c.total_size ||
                               it->second.checksum != c.checksum)) {
    bytes_held_ -= it->second.bytes;
    partial_.erase(it);  // a different payload under the same name: start over
    it = partial_.end();
  }
  if (it == partial_.end()) {
    Partial p;
    p.count = c.count;
    p.total_size = c.total_size;
    p.checksum = c.checksum;
    p.stamp = clock_++;
    it = partial_.emplace(key, std::move(p)).first;
  }
  Partial& p = it->second;
  // Every chunk but the last has one size, the stride; the last holds what remains.
  if (c.index < c.count - 1) {
    const int64_t stride = c.size;
    const bool tiles = stride > 0 && static_cast<int64_t>(p.count - 1) * stride < p.total_size &&
                       p.total_size <= static_cast<int64_t>(p.count) * stride;
    if (!tiles || (p.stride > 0 && p.stride != stride)) {
      ++rejected_;
      return Result::kRejected;
    }
    p.stride = stride;
  }
  if (!p.pieces.count(c.index)) {
    p.pieces.emplace(c.index, c.data);
    p.bytes += c.size;
    bytes_held_ += c.size;
  }
  // Bounded memory: the oldest partial payloads go first.
  while ((partial_.size() > max_partial_ || bytes_held_ > max_bytes_) && partial_.size() > 1) {
    auto oldest = std::min_element(partial_.begin(), partial_.end(),
                                   [](const auto& a, const auto& b) { return a.second.stamp < b.second.stamp; });
    if (oldest == it) break;
    bytes_held_ -= oldest->second.bytes;
    partial_.erase(oldest);
  }
  if (static_cast<int32_t>(p.pieces.size()) < p.count) return Result::kIncomplete;
  // Whole: lay the pieces out and check that they tile the payload exactly.
  std::vector<uint8_t> out(static_cast<size_t>(p.total_size));
  int64_t offset = 0;
  bool ok = true;
  for (const auto& [index, piece] : p.pieces) {
    if (offset + static_cast<int64_t>(piece.size()) > p.total_size) {
      ok = false;
      break;
    }
    if (!piece.empty()) std::memcpy(out.data() + offset, piece.data(), piece.size());
    offset += static_cast<int64_t>(piece.size());
  }
  ok = ok && offset == p.total_size && static_cast<int64_t>(Fnv1a64(out.data(), out.size())) == p.checksum;
  bytes_held_ -= p.bytes;
  partial_.erase(it);
  if (!ok) {
    ++rejected_;
    return Result::kRejected;
  }
  *payload = std::move(out);
  return Result::kComplete;
}

std::vector<int> ChunkAssembler::Missing(const std::string& sender, const std::string& kind, int64_t object_id) const {
  std::vector<int> out;
  auto it = partial_.find(Key{sender, kind, object_id});
  if (it == partial_.end()) return out;
  for (int i = 0; i < it->second.count && out.size() < 4096; ++i)
    if (!it->second.pieces.count(i)) out.push_back(i);
  return out;
}

bool ChunkAssembler::InProgress(const std::string& sender, const std::string& kind, int64_t object_id) const {
  return partial_.count(Key{sender, kind, object_id}) > 0;
}

void ChunkAssembler::ForgetOlder(const std::string& sender, const std::string& kind, int64_t object_id) {
  for (auto it = partial_.begin(); it != partial_.end();) {
    const auto& [s, k, id] = it->first;
    if (s == sender && k == kind && id < object_id) {
      bytes_held_ -= it->second.bytes;
      it = partial_.erase(it);
    }
    else {
      ++it;
    }
  }
}

}  // namespace evolve
