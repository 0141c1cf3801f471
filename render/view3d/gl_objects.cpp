#include "render/view3d/gl_objects.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>

namespace slamlab::render::gl {

Buffer make_buffer() {
  GLuint id = 0;
  glGenBuffers(1, &id);
  return Buffer(id);
}

VertexArray make_vertex_array() {
  GLuint id = 0;
  glGenVertexArrays(1, &id);
  return VertexArray(id);
}

Framebuffer make_framebuffer() {
  GLuint id = 0;
  glGenFramebuffers(1, &id);
  return Framebuffer(id);
}

Renderbuffer make_renderbuffer() {
  GLuint id = 0;
  glGenRenderbuffers(1, &id);
  return Renderbuffer(id);
}

Texture make_texture() {
  GLuint id = 0;
  glGenTextures(1, &id);
  return Texture(id);
}

namespace {

Shader compile(GLenum kind, const char* source, std::string* error) {
  Shader shader(glCreateShader(kind));
  if (!shader) {
    *error = "glCreateShader failed";
    return {};
  }
  glShaderSource(shader.get(), 1, &source, nullptr);
  glCompileShader(shader.get());
  GLint ok = GL_FALSE;
  glGetShaderiv(shader.get(), GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetShaderiv(shader.get(), GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<std::size_t>(length > 0 ? length : 1), '\0');
    glGetShaderInfoLog(shader.get(), static_cast<GLsizei>(log.size()), nullptr, log.data());
    *error = std::string(kind == GL_VERTEX_SHADER ? "vertex" : "fragment") +
             " shader does not compile: " + log.data();
    return {};
  }
  return shader;
}

}  // namespace

Program build_program(const char* vertex_source, const char* fragment_source, std::string* error) {
  Shader vertex = compile(GL_VERTEX_SHADER, vertex_source, error);
  if (!vertex) return {};
  Shader fragment = compile(GL_FRAGMENT_SHADER, fragment_source, error);
  if (!fragment) return {};
  Program program(glCreateProgram());
  if (!program) {
    *error = "glCreateProgram failed";
    return {};
  }
  glAttachShader(program.get(), vertex.get());
  glAttachShader(program.get(), fragment.get());
  glLinkProgram(program.get());
  GLint ok = GL_FALSE;
  glGetProgramiv(program.get(), GL_LINK_STATUS, &ok);
  // The shaders may go once linked: the program keeps what it needs.
  glDetachShader(program.get(), vertex.get());
  glDetachShader(program.get(), fragment.get());
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetProgramiv(program.get(), GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<std::size_t>(length > 0 ? length : 1), '\0');
    glGetProgramInfoLog(program.get(), static_cast<GLsizei>(log.size()), nullptr, log.data());
    *error = std::string("shader program does not link: ") + log.data();
    return {};
  }
  return program;
}

std::string take_errors() {
  std::string text;
  for (int i = 0; i < 16; ++i) {  // bounded: a lost context may report errors forever
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) break;
    const char* name = e == GL_INVALID_ENUM                    ? "GL_INVALID_ENUM"
                       : e == GL_INVALID_VALUE                 ? "GL_INVALID_VALUE"
                       : e == GL_INVALID_OPERATION             ? "GL_INVALID_OPERATION"
                       : e == GL_INVALID_FRAMEBUFFER_OPERATION ? "GL_INVALID_FRAMEBUFFER_OPERATION"
                       : e == GL_OUT_OF_MEMORY                 ? "GL_OUT_OF_MEMORY"
                                                               : "GL error";
    text += (text.empty() ? "" : ", ") + std::string(name);
  }
  return text;
}

namespace {

bool complete(const char* what, int width_px, int height_px, std::string* error) {
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  const std::string errors = take_errors();
  if (status == GL_FRAMEBUFFER_COMPLETE && errors.empty()) return true;
  char code[32];
  std::snprintf(code, sizeof code, "0x%04x", static_cast<unsigned>(status));
  *error = std::string(what) + " framebuffer " + std::to_string(width_px) + "x" +
           std::to_string(height_px) + " is incomplete (status " + code +
           (errors.empty() ? "" : ", " + errors) + ")";
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return false;
}

}  // namespace

bool make_frame_targets(int width_px, int height_px, int samples, FrameTargets* targets,
                        std::string* error) {
  GLint max_samples = 0, max_texture_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  glGetIntegerv(GL_MAX_COLOR_TEXTURE_SAMPLES, &max_texture_samples);
  const GLint available = std::min(max_samples, max_texture_samples);
  if (samples > available) {
    *error = std::to_string(samples) + "x multisampling is not available (GL_MAX_SAMPLES " +
             std::to_string(max_samples) + ", GL_MAX_COLOR_TEXTURE_SAMPLES " +
             std::to_string(max_texture_samples) + ")";
    return false;
  }
  FrameTargets t;
  t.width_px = width_px;
  t.height_px = height_px;
  t.samples = samples;
  t.colour = make_texture();
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, t.colour.get());
  glTexImage2DMultisample(GL_TEXTURE_2D_MULTISAMPLE, samples, GL_RGBA8, width_px, height_px,
                          GL_TRUE);
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, 0);
  t.depth = make_renderbuffer();
  glBindRenderbuffer(GL_RENDERBUFFER, t.depth.get());
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width_px,
                                   height_px);
  t.framebuffer = make_framebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, t.framebuffer.get());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D_MULTISAMPLE,
                         t.colour.get(), 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth.get());
  if (!complete("multisampled", width_px, height_px, error)) return false;
  t.resolved = make_renderbuffer();
  glBindRenderbuffer(GL_RENDERBUFFER, t.resolved.get());
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width_px, height_px);
  t.resolved_framebuffer = make_framebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, t.resolved_framebuffer.get());
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                            t.resolved.get());
  if (!complete("resolve", width_px, height_px, error)) return false;
  *targets = std::move(t);
  return true;
}

}  // namespace slamlab::render::gl
