#pragma once
/// @file
/// Large payloads over LCM (DESIGN.md section 3): a payload (weights, an encoded rollout)
/// is split into chunk_t messages of at most `chunk_bytes` each, published paced, and
/// reassembled by the receiver, which checks sizes and the FNV-1a 64 checksum and never
/// hands out a partial or mismatched payload. Chunks of one payload may arrive in any
/// order, duplicated, or across several retransmissions: the assembler keeps what it has
/// and fills the gaps. Not thread-safe: one owner thread per object.

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "evolve/chunk_t.hpp"

namespace evolve {

/// FNV-1a 64 of `n` bytes.
uint64_t Fnv1a64(const uint8_t* data, size_t n);

/// Who sends a payload and what it is.
struct ChunkHeader {
  std::string run_id;
  std::string sender;
  int64_t seq = 0;        ///< reliable-delivery sequence number (acknowledged by the receiver)
  std::string kind;       ///< "weights", "rollout"
  int64_t object_id = 0;  ///< weight version, job id
};

/// Splits `payload` into ceil(size / chunk_bytes) chunks (one for an empty payload).
/// Throws std::invalid_argument for chunk_bytes < 1.
std::vector<chunk_t> SplitIntoChunks(const ChunkHeader& header, const std::vector<uint8_t>& payload, int chunk_bytes);

/// Publishes `chunks` (all, or those listed in `indices`) on `channel`, sleeping so that
/// the rate stays under `bytes_per_s` (<= 0: unpaced). Returns the bytes published.
size_t PublishChunks(lcm::LCM* lcm, const std::string& channel, const std::vector<chunk_t>& chunks,
                     const std::vector<int>& indices, double bytes_per_s);

class ChunkAssembler {
 public:
  /// At most `max_partial` payloads in progress and `max_bytes` held in all (the oldest is
  /// evicted), none larger than `max_bytes`. Memory grows with the bytes that arrive, never
  /// with what a chunk header claims.
  explicit ChunkAssembler(size_t max_partial = 32, int64_t max_bytes = 256ll << 20);

  enum class Result { kIncomplete, kComplete, kRejected };
  /// Adds one chunk. kComplete: `*payload` holds the whole checksum-verified payload and the
  /// entry is forgotten. kRejected: the chunk is malformed (index out of range, sizes that
  /// disagree, too large) or completed a payload whose checksum is wrong (the entry is
  /// dropped so a retransmission starts clean); counted in rejected().
  Result Add(const chunk_t& chunk, std::vector<uint8_t>* payload);

  /// Indices still missing for (sender, kind, object_id); empty if none is in progress.
  std::vector<int> Missing(const std::string& sender, const std::string& kind, int64_t object_id) const;
  /// True when a payload (sender, kind, object_id) is in progress.
  bool InProgress(const std::string& sender, const std::string& kind, int64_t object_id) const;
  /// Drops every partial payload of `kind` from `sender` with an object id below `object_id`.
  void ForgetOlder(const std::string& sender, const std::string& kind, int64_t object_id);

  long rejected() const { return rejected_; }
  size_t partial() const { return partial_.size(); }

 private:
  using Key = std::tuple<std::string, std::string, int64_t>;
  struct Partial {
    int32_t count = 0;
    int64_t total_size = 0;
    int64_t checksum = 0;
    int64_t stamp = 0;   // arrival order of its first chunk, for eviction
    int64_t stride = 0;  // size of every chunk but the last, once one is seen
    int64_t bytes = 0;   // held in pieces
    std::map<int32_t, std::vector<uint8_t>> pieces;  // what arrived, by index
  };
  size_t max_partial_;
  int64_t max_bytes_;
  std::map<Key, Partial> partial_;
  int64_t clock_ = 0;
  int64_t bytes_held_ = 0;
  long rejected_ = 0;
};

}  // namespace evolve
