#pragma once
/// @file
/// FrameRecorder: appends the current frame of both cameras of a scene, rendered at the
/// renderer's size and downsampled to `image`, to two per-step frame lists (the critic's
/// validation and training rollouts). Render buffers are allocated once and reused. The
/// renderer and the lists must outlive it; one thread.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "actor/sim/scene_renderer.h"
#include "actor/sim/sim_env.h"
#include "learner/observation.h"

namespace evolve {

// Pixels the critic's validation and training rollouts are rendered at, before they are
// downsampled to the critic's image size.
constexpr int kCriticRenderSize = 128;

// Whether a critic can take frames of `size` pixels: it divides the rendered frames (so
// they average down to it) and is a multiple of 16 (three stride-2 convolutions): 32, 64, 128.
constexpr bool IsCriticImageSize(int size) {
  return size > 0 && kCriticRenderSize % size == 0 && size % 16 == 0;
}

// A task's scene and a renderer for it at `size` pixels; throws std::runtime_error with
// the loader's text when either cannot be made.
struct RecordingScene {
  std::unique_ptr<SimEnv> env;
  std::unique_ptr<SceneRenderer> renderer;
  static RecordingScene Create(const TaskSpec& task, int size) {
    RecordingScene s;
    std::string error;
    s.env = SimEnv::Create(task, &error, size);
    if (!s.env) throw std::runtime_error(error);
    s.renderer = SceneRenderer::Create(s.env->model(), size, &error);
    if (!s.renderer) throw std::runtime_error(error);
    return s;
  }
};

class FrameRecorder {
 public:
  FrameRecorder(SceneRenderer& renderer, int render_size, int image, std::vector<std::vector<uint8_t>>* agentview,
                std::vector<std::vector<uint8_t>>* eye_in_hand)
      : renderer_(renderer), render_size_(render_size), image_(image), agentview_(agentview),
        eye_in_hand_(eye_in_hand), small_(static_cast<size_t>(image) * image * 3) {}
  // Renders, downsamples and appends one frame of each camera.
  void Record(const SimEnv& env) {
    renderer_.Render(env.data(), "agentview", &a_);
    renderer_.Render(env.data(), "eye_in_hand", &e_);
    DownsampleImage(a_.data(), render_size_, image_, small_.data());
    agentview_->push_back(small_);
    DownsampleImage(e_.data(), render_size_, image_, small_.data());
    eye_in_hand_->push_back(small_);
  }

 private:
  SceneRenderer& renderer_;
  int render_size_, image_;
  std::vector<std::vector<uint8_t>>*agentview_, *eye_in_hand_;
  std::vector<uint8_t> a_, e_, small_;
};

}  // namespace evolve
