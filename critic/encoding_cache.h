#pragma once
/// @file
/// EncodingCache: the critic's frame encodings, kept so that a frame scored in several
/// pairs is encoded once (issue 15 §4). In interval mode every check pairs the newest
/// frame with the latest milestone, and the milestone was itself the newest frame of an
/// earlier check, so keeping what was encoded halves the encoder's work.
///
/// Content-addressed: an entry is found by the frame's bytes and its instruction (the
/// encoding depends on both through FiLM), and a hit compares them in full, so two
/// different frames never share an encoding, whatever the senders claim about them. It
/// holds at most `capacity` entries and evicts the least recently used (each holds a copy
/// of its frame, 6 s s bytes, and keypoint_size floats). One thread.

#include <cstdint>
#include <list>
#include <string>
#include <unordered_map>
#include <vector>

namespace evolve {

class EncodingCache {
 public:
  /// `capacity` >= 0 entries; 0 keeps nothing (every Find misses).
  explicit EncodingCache(int capacity);

  /// The encoding stored for this frame (frame_size bytes) under this instruction, or
  /// nullptr. Valid until the next Insert. Counts a hit or a miss.
  const std::vector<float>* Find(const uint8_t* frame, int frame_size, const std::string& instruction);
  /// Stores an encoding (replacing one for the same frame and instruction), evicting the
  /// least recently used entry when full.
  void Insert(const uint8_t* frame, int frame_size, const std::string& instruction, std::vector<float> encoding);

  int size() const { return static_cast<int>(entries_.size()); }
  int capacity() const { return capacity_; }
  long hits() const { return hits_; }
  long misses() const { return misses_; }
  long evictions() const { return evictions_; }

 private:
  struct Entry {
    uint64_t key;
    std::string instruction;
    std::vector<uint8_t> frame;
    std::vector<float> encoding;
  };
  using List = std::list<Entry>;
  static uint64_t Key(const uint8_t* frame, int frame_size, const std::string& instruction);
  List::iterator Lookup(uint64_t key, const uint8_t* frame, int frame_size, const std::string& instruction);

  int capacity_;
  List entries_;  // most recently used first
  std::unordered_multimap<uint64_t, List::iterator> index_;
  long hits_ = 0, misses_ = 0, evictions_ = 0;
};

}  // namespace evolve
