// The EGL backend of gl::Context, for systems without OSMesa (Mesa >= 25.1): a surfaceless
// Mesa display (EGL_PLATFORM_SURFACELESS_MESA) has no framebuffer 0, which the 3-D view
// does not need (it draws into framebuffer objects and reads them back).

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <mutex>

#include "render/view3d/gl_context.hpp"
#include "render/view3d/gl_objects.hpp"

namespace slamlab::render::gl {

namespace {

// The surfaceless display is one per process and shared by every thread's context:
// initialized with the first context, terminated with the last.
std::mutex display_mutex;
int display_users = 0;
EGLDisplay shared_display = EGL_NO_DISPLAY;

EGLDisplay acquire_display(std::string* error) {
  std::lock_guard<std::mutex> lock(display_mutex);
  if (display_users == 0) {
    EGLDisplay display =
        eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor)) {
      *error =
          "EGL: no surfaceless Mesa display (EGL_PLATFORM_SURFACELESS_MESA; is libegl-mesa0 "
          "installed?)";
      return EGL_NO_DISPLAY;
    }
    shared_display = display;
  }
  ++display_users;
  return shared_display;
}

void release_display() {
  std::lock_guard<std::mutex> lock(display_mutex);
  if (--display_users == 0) {
    eglTerminate(shared_display);
    shared_display = EGL_NO_DISPLAY;
  }
}

}  // namespace

struct Context::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;

  ~Impl() {
    if (context != EGL_NO_CONTEXT) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
      // EGL keeps state per thread; a worker thread ending without this leaks it.
      eglReleaseThread();
    }
    if (display != EGL_NO_DISPLAY) release_display();
  }
};

Context::Context(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Context::~Context() = default;

std::unique_ptr<Context> Context::create(std::string* error) {
  auto impl = std::make_unique<Impl>();
  impl->display = acquire_display(error);
  if (impl->display == EGL_NO_DISPLAY) return nullptr;
  if (!eglBindAPI(EGL_OPENGL_API)) {
    *error = "EGL: desktop OpenGL is not available (eglBindAPI failed)";
    return nullptr;
  }
  // EGL_SURFACE_TYPE defaults to windows, which a surfaceless display has none of.
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (!eglChooseConfig(impl->display, config_attributes, &config, 1, &configs) || configs < 1) {
    *error = "EGL: no OpenGL-renderable config on the surfaceless display";
    return nullptr;
  }
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                       3,
                                       EGL_CONTEXT_MINOR_VERSION,
                                       3,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
  impl->context = eglCreateContext(impl->display, config, EGL_NO_CONTEXT, context_attributes);
  if (impl->context == EGL_NO_CONTEXT) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", static_cast<unsigned>(eglGetError()));
    *error = std::string("EGL cannot create an OpenGL 3.3 core context (error ") + code + ")";
    return nullptr;
  }
  return std::unique_ptr<Context>(new Context(std::move(impl)));
}

bool Context::make_current(std::string* error) {
  if (!eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context)) {
    *error = "EGL: eglMakeCurrent without a surface failed (EGL_KHR_surfaceless_context missing?)";
    return false;
  }
  return true;
}

bool Context::is_current() const { return eglGetCurrentContext() == impl_->context; }

std::string Context::description() const {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string("EGL surfaceless, ") + (renderer ? renderer : "?") + ", OpenGL " +
         (version ? version : "?");
}

}  // namespace slamlab::render::gl
