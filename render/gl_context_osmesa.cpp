// The OSMesa backend of gl::Context: llvmpipe renders into our buffer directly, so framebuffer
// 0 *is* the BGRA buffer and a frame needs no copy (see shared/notes/rendering.md).

#include <GL/osmesa.h>

#include "render/gl_context.hpp"
#include "render/gl_objects.hpp"

namespace slamlab::render::gl {

struct Context::Impl {
  OSMesaContext context = nullptr;
  int width_px = 0, height_px = 0;
  const unsigned char* bgra = nullptr;
  ~Impl() {
    if (context) OSMesaDestroyContext(context);
  }
};

Context::Context(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Context::~Context() = default;

std::unique_ptr<Context> Context::create(std::string* error) {
  auto impl = std::make_unique<Impl>();
  // No depth or stencil in framebuffer 0: we draw into a multisampled FBO that has them.
  const int attributes[] = {OSMESA_FORMAT,        OSMESA_BGRA,          OSMESA_DEPTH_BITS,
                            0,                    OSMESA_STENCIL_BITS,  0,
                            OSMESA_ACCUM_BITS,    0,                    OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,  OSMESA_CONTEXT_MAJOR_VERSION, 3,
                            OSMESA_CONTEXT_MINOR_VERSION, 3,            0};
  impl->context = OSMesaCreateContextAttribs(attributes, nullptr);
  if (!impl->context) {
    *error = "OSMesa cannot create an OpenGL 3.3 core context (OSMesaCreateContextAttribs failed)";
    return nullptr;
  }
  return std::unique_ptr<Context>(new Context(std::move(impl)));
}

bool Context::make_current(unsigned char* bgra, int width_px, int height_px, std::string* error) {
  if (!OSMesaMakeCurrent(impl_->context, bgra, GL_UNSIGNED_BYTE, width_px, height_px)) {
    *error = "OSMesaMakeCurrent failed for a " + std::to_string(width_px) + "x" + std::to_string(height_px) + " buffer";
    return false;
  }
  // Row 0 of the buffer is the top row, as Cairo expects.
  OSMesaPixelStore(OSMESA_Y_UP, 0);
  impl_->width_px = width_px;
  impl_->height_px = height_px;
  impl_->bgra = bgra;
  return true;
}

bool Context::is_current(const unsigned char* bgra) const {
  return OSMesaGetCurrentContext() == impl_->context && impl_->bgra == bgra;
}

bool Context::resolve(unsigned multisample_fbo, std::string* error) {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, multisample_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, impl_->width_px, impl_->height_px, 0, 0, impl_->width_px, impl_->height_px,
                    GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glFinish();  // the buffer is complete only after the pipeline drained
  const std::string errors = take_errors();
  if (!errors.empty()) {
    *error = "resolving the multisampled frame failed: " + errors;
    return false;
  }
  return true;
}

std::string Context::description() const {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string("OSMesa, ") + (renderer ? renderer : "?") + ", OpenGL " + (version ? version : "?");
}

}  // namespace slamlab::render::gl
