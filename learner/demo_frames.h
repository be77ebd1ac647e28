#pragma once
/// @file
/// DemoFrames: the demonstration frames a test-time-training run anchors its policy to
/// (DemoAnchor), as plain data with a small file format of its own. `evolve ttt` reads the
/// demonstrations from HDF5 (it links the simulator layer) and writes RUN/demo_anchor.bin;
/// the learner process reads that file, so that evolve-learner links no HDF5 (issue 14's
/// layout rule, tests/layout/check_no_simulator_links.sh). Why not a library format: the
/// file is a flat array of fixed-size records read once at start; a checksum guards it.
///
/// Layout (little endian): "EVDA" u32 version=1, i32 image, i32 frames, i32 instructions;
/// per instruction i32 count then that many i32 tokens; per frame i32 tokens_index,
/// kTokens i32 targets, kProprioDims f32, image*image*3 u8 agentview, the same eye-in-hand;
/// then u64 FNV-1a of everything before it. Plain value type.

#include <string>
#include <vector>

#include "learner/sft_dataset.h"

namespace evolve {

struct DemoFrames {
  int image = 0;                                   ///< pixels per side of each camera frame
  std::vector<std::vector<int>> instruction_tokens;  ///< indexed by Frame::tokens_index
  std::vector<SftDataset::Frame> frames;

  /// At most `max_frames` of `data`'s frames (>= 1), evenly strided over the whole dataset
  /// (every frame when it holds no more), with the instructions they use.
  static DemoFrames FromDataset(const SftDataset& data, int max_frames);
  /// Writes the file atomically; false with `*error` naming the path.
  bool Save(const std::string& path, std::string* error) const;
  /// Reads a file Save wrote; false with `*error` naming the path and what is wrong (not
  /// this format, truncated, a bad checksum, an index out of range).
  static bool Load(const std::string& path, DemoFrames* out, std::string* error);
};

}  // namespace evolve
