#pragma once

// OpenGL object names owned by RAII types. Private to render/ (the 3-D view): include it
// only from .cpp files compiled with GL_GLEXT_PROTOTYPES. An object must die while its
// context is current; the owners (View3dRenderer, GlContext) order their members for that.

#include <GL/gl.h>
#include <GL/glext.h>

#include <string>
#include <utility>

namespace slamlab::render::gl {

// A move-only GL name with the function that deletes it.
template <void (*Delete)(GLuint)>
class Name {
 public:
  Name() = default;
  explicit Name(GLuint id) : id_(id) {}
  ~Name() { reset(); }
  Name(const Name&) = delete;
  Name& operator=(const Name&) = delete;
  Name(Name&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
  Name& operator=(Name&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }
  GLuint get() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_ != 0) Delete(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

inline void delete_buffer(GLuint id) { glDeleteBuffers(1, &id); }
inline void delete_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
inline void delete_framebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
inline void delete_renderbuffer(GLuint id) { glDeleteRenderbuffers(1, &id); }
inline void delete_texture(GLuint id) { glDeleteTextures(1, &id); }
inline void delete_shader(GLuint id) { glDeleteShader(id); }
inline void delete_program(GLuint id) { glDeleteProgram(id); }

using Buffer = Name<delete_buffer>;
using VertexArray = Name<delete_vertex_array>;
using Framebuffer = Name<delete_framebuffer>;
using Renderbuffer = Name<delete_renderbuffer>;
using Texture = Name<delete_texture>;
using Shader = Name<delete_shader>;
using Program = Name<delete_program>;

Buffer make_buffer();
VertexArray make_vertex_array();
Framebuffer make_framebuffer();
Renderbuffer make_renderbuffer();
Texture make_texture();

// Compiles and links; an empty Program with the compiler's or linker's log in *error.
Program build_program(const char* vertex_source, const char* fragment_source, std::string* error);

// The pending GL errors as text ("GL_INVALID_OPERATION ..."), empty when there are none.
std::string take_errors();

// The framebuffers of one frame size: a multisampled colour texture + depth to draw into,
// and a single-sampled RGBA8 one that the resolve shader writes (only where something was
// drawn) and glReadPixels reads. The colour is a texture, not a renderbuffer, so that a
// shader can resolve parts of it (glBlitFramebuffer resolves all of it, slowly on llvmpipe).
struct FrameTargets {
  Texture colour;
  Renderbuffer depth;
  Framebuffer framebuffer;
  Renderbuffer resolved;
  Framebuffer resolved_framebuffer;
  int width_px = 0, height_px = 0, samples = 0;
};
// False with the reason (samples above GL_MAX_SAMPLES, incomplete framebuffer, ...).
bool make_frame_targets(int width_px, int height_px, int samples, FrameTargets* targets,
                        std::string* error);

}  // namespace slamlab::render::gl
