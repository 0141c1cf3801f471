#pragma once

// An off-screen OpenGL core-profile context with no display and no GPU. The backend is
// chosen at configure time (SLAMLAB_GL_BACKEND): OSMesa, or an EGL surfaceless context
// where Mesa no longer ships OSMesa (removed in 25.1). Both render into a caller-owned BGRA
// buffer whose row 0 is the top row, the byte layout of a Cairo RGB24 image surface.
// A context is current on the thread that called make_current(); use one per thread.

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

  // Makes the context current on this thread with `bgra` (width * height * 4 bytes, kept
  // alive by the caller while current) as the frame's destination.
  bool make_current(unsigned char* bgra, int width_px, int height_px, std::string* error);

  // Whether make_current(bgra, ...) is in effect on this thread (so it can be skipped: with
  // OSMesa, making current again rebinds the buffer, which costs a frame's worth of work).
  bool is_current(const unsigned char* bgra) const;

  // Resolves the multisampled framebuffer `multisample_fbo` (the size given to
  // make_current) into the BGRA buffer; when it returns, the buffer holds the frame.
  bool resolve(unsigned multisample_fbo, std::string* error);

  // "OSMesa" or "EGL surfaceless", with the GL renderer and version once current.
  std::string description() const;

  struct Impl;

 private:
  explicit Context(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slamlab::render::gl
