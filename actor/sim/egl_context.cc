#include "actor/sim/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <vector>

namespace evolve {
namespace {

std::string EglError(const char* step) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%s failed (EGL error 0x%04x)", step, eglGetError());
  return buf;
}

}  // namespace

EglContext* EglContext::Acquire(std::string* error) {
  static std::mutex mu;
  static std::unique_ptr<EglContext> instance;
  static std::string init_error;
  std::lock_guard<std::mutex> lock(mu);
  if (!instance && init_error.empty()) {
    std::unique_ptr<EglContext> c(new EglContext());
    if (c->Init(&init_error)) instance = std::move(c);
  }
  if (!instance) {
    *error = "headless OpenGL through EGL is unavailable: " + init_error;
    return nullptr;
  }
  instance->MakeCurrent();
  return instance.get();
}

bool EglContext::Init(std::string* error) {
  // llvmpipe rasterises on LP_NUM_THREADS helper threads (one per CPU by default). Frames
  // here are 64-128 pixels, a few tiles each, and a TTT run or an evaluation already keeps
  // every core busy with other processes, so handing tiles to helpers costs more than it
  // saves: rendering in the calling thread was 10-23% faster per frame on this machine
  // under a TTT load (README, "Measured here"), with the same pixels. A value the user set
  // is kept. Set before the driver is loaded (eglInitialize reads it).
  ::setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!query_devices || !get_platform_display) {
    *error = "EGL lacks EGL_EXT_device_enumeration / EGL_EXT_platform_device";
    return false;
  }
  EGLint num = 0;
  if (!query_devices(0, nullptr, &num) || num <= 0) {
    *error = EglError("eglQueryDevicesEXT");
    return false;
  }
  std::vector<EGLDeviceEXT> devices(num);
  query_devices(num, devices.data(), &num);
  int first = 0, last = num - 1;
  if (const char* pick = std::getenv("EVOLVE_EGL_DEVICE")) {
    first = last = std::atoi(pick);
    if (first < 0 || first >= num) {
      *error = "EVOLVE_EGL_DEVICE=" + std::string(pick) + " but only " + std::to_string(num) + " EGL devices exist";
      return false;
    }
  }
  std::string tried;
  for (int i = first; i <= last; ++i) {
    EGLDisplay dpy = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    EGLint major = 0, minor = 0;
    if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, &major, &minor)) {
      tried += " device " + std::to_string(i) + ": " + EglError("eglInitialize") + ";";
      continue;
    }
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                                     EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8, EGL_DEPTH_SIZE, 24,
                                     EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config;
    EGLint num_configs = 0;
    if (!eglChooseConfig(dpy, config_attribs, &config, 1, &num_configs) || num_configs < 1) {
      tried += " device " + std::to_string(i) + ": no RGBA8/depth24 OpenGL pbuffer config;";
      eglTerminate(dpy);
      continue;
    }
    const EGLint pbuffer_attribs[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    EGLSurface surface = eglCreatePbufferSurface(dpy, config, pbuffer_attribs);
    if (!eglBindAPI(EGL_OPENGL_API)) {
      tried += " device " + std::to_string(i) + ": " + EglError("eglBindAPI") + ";";
      eglTerminate(dpy);
      continue;
    }
    EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, nullptr);
    if (ctx == EGL_NO_CONTEXT || !eglMakeCurrent(dpy, surface, surface, ctx)) {
      tried += " device " + std::to_string(i) + ": " + EglError("eglCreateContext/eglMakeCurrent") + ";";
      eglTerminate(dpy);
      continue;
    }
    display_ = dpy;
    context_ = ctx;
    surface_ = surface;
    const GLubyte* r = glGetString(GL_RENDERER);
    renderer_ = r ? reinterpret_cast<const char*>(r) : "unknown";
    return true;
  }
  *error = "no EGL device gave an OpenGL context:" + tried;
  return false;
}

void EglContext::MakeCurrent() {
  eglMakeCurrent(static_cast<EGLDisplay>(display_), static_cast<EGLSurface>(surface_),
                 static_cast<EGLSurface>(surface_), static_cast<EGLContext>(context_));
}

}  // namespace evolve
