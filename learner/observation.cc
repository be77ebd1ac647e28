#include "learner/observation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace evolve {

void StackCameras(const uint8_t* agentview, const uint8_t* eye_in_hand, int S, int s, int sx, int sy, float* out) {
  if (S < s || S % s != 0) {
    throw std::invalid_argument("observation image size " + std::to_string(S) + " must be a multiple of the network's " +
                                std::to_string(s));
  }
  const int f = S / s;
  const float scale = 1.0f / (255.0f * f * f);
  const uint8_t* cams[2] = {agentview, eye_in_hand};
  for (int cam = 0; cam < 2; ++cam) {
    const uint8_t* img = cams[cam];
    for (int y = 0; y < s; ++y) {
      const int yy = std::clamp(y - sy, 0, s - 1);
      for (int x = 0; x < s; ++x) {
        const int xx = std::clamp(x - sx, 0, s - 1);
        float acc[3] = {0, 0, 0};
        for (int dy = 0; dy < f; ++dy) {
          const uint8_t* src = img + ((yy * f + dy) * S + xx * f) * 3;
          for (int dx = 0; dx < f; ++dx)
            for (int ch = 0; ch < 3; ++ch) acc[ch] += src[dx * 3 + ch];
        }
        for (int ch = 0; ch < 3; ++ch) out[((cam * 3 + ch) * s + y) * s + x] = acc[ch] * scale - 0.5f;
      }
    }
  }
}

int StackLevels(int S, int s) { return 255 * (S / s) * (S / s); }

int16_t QuantizeStacked(float value, int levels) {
  return static_cast<int16_t>(std::lround((static_cast<double>(value) + 0.5) * levels));
}

float DequantizeStacked(int16_t q, int levels) {
  const float scale = 1.0f / static_cast<float>(levels);  // as StackCameras computes it
  return static_cast<float>(q) * scale - 0.5f;
}

std::array<float, kProprioDims> PolicyProprio(const double* ee_pos, const double* ee_ori, const double* gripper,
                                              int grasp_cycles) {
  std::array<float, kProprioDims> p;
  for (int i = 0; i < 3; ++i) p[i] = static_cast<float>(3.0 * ee_pos[i]);
  for (int i = 0; i < 3; ++i) p[3 + i] = static_cast<float>(ee_ori[i]);
  for (int i = 0; i < 2; ++i) p[6 + i] = static_cast<float>(20.0 * gripper[i]);
  p[8] = static_cast<float>(std::min(grasp_cycles, 4)) / 4.0f;
  return p;
}

void DownsampleImage(const uint8_t* in, int S, int s, uint8_t* out) {
  if (S % s != 0) throw std::invalid_argument("image size " + std::to_string(S) + " is not a multiple of " + std::to_string(s));
  const int f = S / s;
  if (f == 2) {  // every recorded frame (128 to 64): the same sums and rounding, unrolled
    const int row = S * 3;
    for (int y = 0; y < s; ++y) {
      const uint8_t* a = in + 2 * y * row;
      const uint8_t* b = a + row;
      uint8_t* o = out + y * s * 3;
      for (int x = 0; x < s; ++x)
        for (int c = 0; c < 3; ++c) {
          const int i = 6 * x + c;
          o[3 * x + c] = static_cast<uint8_t>((a[i] + a[i + 3] + b[i] + b[i + 3] + 2) / 4);
        }
    }
    return;
  }
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x)
      for (int c = 0; c < 3; ++c) {
        int acc = 0;
        for (int dy = 0; dy < f; ++dy)
          for (int dx = 0; dx < f; ++dx) acc += in[((y * f + dy) * S + x * f + dx) * 3 + c];
        out[(y * s + x) * 3 + c] = static_cast<uint8_t>((acc + f * f / 2) / (f * f));
      }
}

}  // namespace evolve
