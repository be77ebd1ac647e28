#pragma once
/// @file
/// SceneRenderer: renders one SimEnv's model from its named cameras into RGB8 buffers,
/// offscreen, in the process's EglContext. Owns the mjvScene and the model's mjrContext
/// (textures, buffers); it must be used on the thread that created it, and the model it
/// was made for must outlive it. Shadows and multisampling are off in the scenes (see
/// mjcf_builder.h), which takes a 128x128 frame to under a millisecond on llvmpipe.

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace evolve {

class SceneRenderer {
 public:
  /// Returns null and sets `*error` when there is no GL context, or when `size` exceeds the
  /// model's offscreen buffer (`<visual><global offwidth offheight>`) or is outside [8, 2048].
  static std::unique_ptr<SceneRenderer> Create(const mjModel* model, int size, std::string* error);
  ~SceneRenderer();

  /// Renders camera `camera` of the current state into `rgb` (size*size*3 bytes, row 0 at the
  /// top). Throws std::invalid_argument for an unknown camera name.
  void Render(const mjData* data, const std::string& camera, uint8_t* rgb);
  /// Same, into a vector resized as needed.
  void Render(const mjData* data, const std::string& camera, std::vector<uint8_t>* rgb);

  int size() const { return size_; }

 private:
  SceneRenderer(const mjModel* model, int size);
  const mjModel* model_;
  int size_;
  mjvScene scene_;
  mjvOption option_;
  mjvCamera camera_;
  mjrContext context_;
  std::vector<uint8_t> flip_;
};

}  // namespace evolve
