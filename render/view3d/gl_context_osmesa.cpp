// The OSMesa backend of gl::Context. OSMesa needs a buffer to make a context current; ours
// is a token 1x1 one, since frames go to framebuffer objects (see gl_context.hpp).

#include <GL/osmesa.h>

#include "render/view3d/gl_context.hpp"
#include "render/view3d/gl_objects.hpp"

namespace slamlab::render::gl {

struct Context::Impl {
  OSMesaContext context = nullptr;
  unsigned char token[4] = {0, 0, 0, 0};
  ~Impl() {
    if (context) OSMesaDestroyContext(context);
  }
};

Context::Context(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Context::~Context() = default;

std::unique_ptr<Context> Context::create(std::string* error) {
  auto impl = std::make_unique<Impl>();
  // No depth or stencil in framebuffer 0: we draw into a multisampled FBO that has them.
  const int attributes[] = {OSMESA_FORMAT,
                            OSMESA_BGRA,
                            OSMESA_DEPTH_BITS,
                            0,
                            OSMESA_STENCIL_BITS,
                            0,
                            OSMESA_ACCUM_BITS,
                            0,
                            OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION,
                            3,
                            OSMESA_CONTEXT_MINOR_VERSION,
                            3,
                            0};
  impl->context = OSMesaCreateContextAttribs(attributes, nullptr);
  if (!impl->context) {
    *error = "OSMesa cannot create an OpenGL 3.3 core context (OSMesaCreateContextAttribs failed)";
    return nullptr;
  }
  return std::unique_ptr<Context>(new Context(std::move(impl)));
}

bool Context::make_current(std::string* error) {
  if (!OSMesaMakeCurrent(impl_->context, impl_->token, GL_UNSIGNED_BYTE, 1, 1)) {
    *error = "OSMesaMakeCurrent failed";
    return false;
  }
  return true;
}

bool Context::is_current() const { return OSMesaGetCurrentContext() == impl_->context; }

std::string Context::description() const {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string("OSMesa, ") + (renderer ? renderer : "?") + ", OpenGL " +
         (version ? version : "?");
}

}  // namespace slamlab::render::gl
