#include "actor/sim/scene_renderer.h"

#include <cstring>
#include <stdexcept>

#include "actor/sim/egl_context.h"

namespace evolve {

std::unique_ptr<SceneRenderer> SceneRenderer::Create(const mjModel* model, int size, std::string* error) {
  if (size < 8 || size > 2048) {
    *error = "render size must be in [8, 2048] pixels, got " + std::to_string(size);
    return nullptr;
  }
  if (size > model->vis.global.offwidth || size > model->vis.global.offheight) {
    *error = "render size " + std::to_string(size) + " exceeds the scene's offscreen buffer " +
             std::to_string(model->vis.global.offwidth) + "x" + std::to_string(model->vis.global.offheight) +
             " (build the scene with a larger render_size)";
    return nullptr;
  }
  if (!EglContext::Acquire(error)) return nullptr;
  return std::unique_ptr<SceneRenderer>(new SceneRenderer(model, size));
}

SceneRenderer::SceneRenderer(const mjModel* model, int size) : model_(model), size_(size) {
  mjv_defaultScene(&scene_);
  mjv_defaultOption(&option_);
  mjv_defaultCamera(&camera_);
  mjr_defaultContext(&context_);
  mjv_makeScene(model_, &scene_, 2000);
  mjr_makeContext(model_, &context_, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  camera_.type = mjCAMERA_FIXED;
  flip_.resize(static_cast<size_t>(size) * size * 3);
}

SceneRenderer::~SceneRenderer() {
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

void SceneRenderer::Render(const mjData* data, const std::string& camera, uint8_t* rgb) {
  const int id = mj_name2id(model_, mjOBJ_CAMERA, camera.c_str());
  if (id < 0) throw std::invalid_argument("scene has no camera '" + camera + "'; accepted: agentview, eye_in_hand");
  camera_.fixedcamid = id;
  mjrRect viewport = {0, 0, size_, size_};
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  mjv_updateScene(model_, const_cast<mjData*>(data), &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  mjr_render(viewport, &scene_, &context_);
  mjr_readPixels(flip_.data(), nullptr, viewport, &context_);
  // OpenGL's rows run bottom-up; images run top-down.
  const size_t row = static_cast<size_t>(size_) * 3;
  for (int y = 0; y < size_; ++y) std::memcpy(rgb + y * row, flip_.data() + (size_ - 1 - y) * row, row);
}

void SceneRenderer::Render(const mjData* data, const std::string& camera, std::vector<uint8_t>* rgb) {
  rgb->resize(static_cast<size_t>(size_) * size_ * 3);
  Render(data, camera, rgb->data());
}

}  // namespace evolve
