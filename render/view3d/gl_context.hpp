#pragma once

// An off-screen OpenGL core-profile context with no display and no GPU. The backend is
// chosen at configure time (SLAMLAB_GL_BACKEND): OSMesa, or an EGL surfaceless context
// where Mesa no longer ships OSMesa (removed in 25.1). Frames are drawn into framebuffer
// objects and read back with glReadPixels, the same on both backends; the default
// framebuffer is never drawn into. A context is current on the thread that called
// make_current(); use one per thread.

#include <memory>
#include <string>

namespace slamlab::render::gl {

class Context {
 public:
  // Null with the reason in *error when no context can be made.
  static std::unique_ptr<Context> create(std::string* error);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Makes the context current on this thread.
  bool make_current(std::string* error);
  // Whether it is current on this thread (so that make_current can be skipped).
  bool is_current() const;

  // "OSMesa" or "EGL surfaceless", with the GL renderer and version once current.
  std::string description() const;

  struct Impl;

 private:
  explicit Context(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slamlab::render::gl
