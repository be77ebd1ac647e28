#pragma once
/// @file
/// The network input, made in one place: camera images averaged down and stacked as the
/// policy's and the critic's image tensor, their exact integer coding for the wire (so the
/// learner sees bit-identical inputs), image down-sampling for stored frames, and
/// proprioception scaled as the policy takes it. Pure functions of their arguments; safe
/// from any thread.

#include <array>
#include <cstdint>
#include <vector>

namespace evolve {

/// ee_pos (3), ee_ori (3), gripper (2), grasp cycles so far (1). A policy without the
/// phase input (VlaPolicyConfig::phase 0, every checkpoint before it) reads the first 8.
inline constexpr int kProprioDims = 9;
inline constexpr int kBodyProprioDims = 8;

/// Counts completed grasp cycles (the gripper commanded closed, then open again) over the
/// executed actions of an episode: a sign of where in a multi-step task the robot is that
/// needs no oracle. Hysteresis: closed above +0.5, open below -0.5. Plain value type.
class GraspCycleCounter {
 public:
  /// `grip` is the gripper dimension of the action just executed (-1 open, +1 closed).
  void Add(double grip) {
    if (grip > 0.5) {
      closed_ = true;
    } else if (grip < -0.5 && closed_) {
      closed_ = false;
      ++cycles_;
    }
  }
  int cycles() const { return cycles_; }

 private:
  bool closed_ = false;
  int cycles_ = 0;
};

/// Both cameras (S x S x 3 RGB each, S a multiple of s) averaged down to s x s, stacked
/// as 6 CHW channels in [-0.5, 0.5] into `out` (6 * s * s floats), translated by
/// (shift_x, shift_y) pixels with edge replication (augmentation; 0 at inference).
void StackCameras(const uint8_t* agentview, const uint8_t* eye_in_hand, int S, int s, int shift_x, int shift_y,
                  float* out);

/// StackCameras' values are q * (1 / levels) - 0.5 for integers q in [0, levels], with
/// levels = 255 (S / s)^2: this codes them exactly as integers (rollouts travel so).
int StackLevels(int S, int s);
int16_t QuantizeStacked(float value, int levels);
float DequantizeStacked(int16_t q, int levels);

/// One observation as the policy sees it.
struct PolicyObservation {
  const uint8_t* agentview = nullptr;    ///< S x S x 3 RGB, row-major
  const uint8_t* eye_in_hand = nullptr;  ///< S x S x 3 RGB
  int image_size = 0;                    ///< S: a multiple of the policy's input size
  std::array<float, kProprioDims> proprio{};
  std::vector<int> tokens;               ///< instruction tokens
};

/// Proprioception as the policy takes it (scaled to comparable ranges); the last value is
/// min(grasp_cycles, 4) / 4.
std::array<float, kProprioDims> PolicyProprio(const double* ee_pos, const double* ee_ori, const double* gripper,
                                              int grasp_cycles = 0);

/// Downsamples an S x S x 3 image by an integer factor to `out` (s x s x 3).
void DownsampleImage(const uint8_t* in, int S, int s, uint8_t* out);

}  // namespace evolve
