#pragma once
/// @file
/// EglContext: the process's one headless OpenGL context, made through EGL's device
/// platform (eglQueryDevicesEXT + eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT)), which
/// works on Mesa's llvmpipe (CPUs) and on NVIDIA GPUs with no display server. Plain
/// eglGetDisplay(EGL_DEFAULT_DISPLAY) fails without a display, so it is not used.
///
/// The context is created on first use and made current on the calling thread; rendering
/// must then stay on that thread. EVOLVE_EGL_DEVICE=N picks the N-th device. On llvmpipe
/// the context rasterises in the calling thread (LP_NUM_THREADS=0 unless the environment
/// sets it): small frames on busy cores render faster without helper threads, with the
/// same pixels.

#include <string>

namespace evolve {

class EglContext {
 public:
  /// The process's context, created on first call. Returns null and sets `*error` (which
  /// EGL step failed, with its error code) when no device gives a context.
  static EglContext* Acquire(std::string* error);

  /// Makes the context current on the calling thread.
  void MakeCurrent();
  /// Human-readable GL renderer string ("llvmpipe (LLVM 15.0.6, 256 bits)").
  const std::string& renderer() const { return renderer_; }

  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

 private:
  EglContext() = default;
  bool Init(std::string* error);
  void* display_ = nullptr;
  void* context_ = nullptr;
  void* surface_ = nullptr;
  std::string renderer_;
};

}  // namespace evolve
