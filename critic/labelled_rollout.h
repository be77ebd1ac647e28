#pragma once
/// @file
/// LabelledRollout: one recorded rollout with a progress label per frame, the critic
/// trainer's second source of pairs beside the demonstrations (whose labels are their time
/// progress). Made offline in the critic's seed range, never from test-time rollouts: a
/// stall keeps its progress flat, a drop or a misplaced object sends it back to where its
/// sub-goal began. Plain data; read-only once built, safe to share across threads.

#include <cstdint>
#include <string>
#include <vector>

namespace evolve {

struct LabelledRollout {
  int task = 0;
  std::string instruction;
  std::string kind;  ///< "stall", "drop", "wrong-target", "success"
  int image = 0;     ///< frame size (square), the critic's input size
  /// One image x image x 3 frame per step of each camera, step 0 first.
  std::vector<std::vector<uint8_t>> agentview, eye_in_hand;
  /// Progress in [0, 1] of each frame (same length as the frames).
  std::vector<float> progress;
  int frames() const { return static_cast<int>(progress.size()); }
};

}  // namespace evolve
