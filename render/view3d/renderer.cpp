// The 3-D view, drawn in two layers on one BGRA buffer:
// - the floor and everything flat on it (grid, axes, paths, trajectories, ellipses, sensor
//   disc, rays) with Cairo, through the camera: flat polygons project exactly, Cairo's
//   coverage anti-aliasing is finer than 4x multisampling, and the parts that do not change
//   over a run (floor, grid, planned path) are drawn once and copied for the next frames;
// - the solids (pillars, robots, discs, ellipsoids) with OpenGL into a 4x multisampled
//   framebuffer, resolved by a shader only in the tiles the solids cover, read back with
//   premultiplied alpha and composited over the floor by Cairo in those tiles.
// Then the labels with Cairo. Most of the picture is floor, which llvmpipe would otherwise
// shade and resolve at four samples a pixel (bench/README.md, "3-D view").

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "render/cairo_util.hpp"
#include "render/style.hpp"
#include "render/view3d.hpp"
#include "render/view3d/coverage.hpp"
#include "render/view3d/floor.hpp"
#include "render/view3d/gl_context.hpp"
#include "render/view3d/gl_objects.hpp"
#include "render/view3d/labels.hpp"
#include "render/view3d/mesh.hpp"
#include "render/view3d/shaders.hpp"
#include "render/view3d/solids.hpp"

namespace slamlab::render {

using v3d::Coverage;
using v3d::Crop;
using v3d::Geometry;
using v3d::StaticKey;
using v3d::TileRect;
using v3d::Vertex;

namespace {

// One output size: the frame (BGRA, Cairo RGB24), the solids' layer read back from GL
// (premultiplied BGRA, Cairo ARGB32), the static floor kept for the next frame, and the
// framebuffers.
struct Target {
  int width_px = 0, height_px = 0, samples = 0;
  std::vector<unsigned char> pixels, layer_pixels, static_pixels;
  SurfacePtr surface, layer;  // after the pixels: they point into them, so they go first
  StaticKey static_key;
  bool has_static = false;
  // Framebuffers of the sizes the solids' bounding box was rounded up to, the last used
  // first: clearing 4 samples of colour and depth costs in proportion to the area.
  std::vector<gl::FrameTargets> framebuffers;
};

gl::FrameTargets* framebuffers_for(Target& target, const Crop& crop, std::string* error) {
  std::vector<gl::FrameTargets>& list = target.framebuffers;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i].width_px == crop.width_px && list[i].height_px == crop.height_px) {
      std::rotate(list.begin(), list.begin() + static_cast<std::ptrdiff_t>(i),
                  list.begin() + static_cast<std::ptrdiff_t>(i) + 1);
      return &list.front();
    }
  }
  gl::FrameTargets made;
  if (!gl::make_frame_targets(crop.width_px, crop.height_px, target.samples, &made, error))
    return nullptr;
  if (list.size() >= 2) list.pop_back();  // two are plenty: a run's box grows slowly
  list.insert(list.begin(), std::move(made));
  return &list.front();
}

void upload_uniform(GLint location, const Eigen::Matrix4d& m) {
  const Eigen::Matrix4f f = m.cast<float>();
  glUniformMatrix4fv(location, 1, GL_FALSE, f.data());  // Eigen is column-major, as GL
}

double seconds_since(std::chrono::steady_clock::time_point* t) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - *t).count();
  *t = now;
  return s;
}

}  // namespace

struct View3dRenderer::Impl {
  // Declaration order is destruction order reversed: the context outlives every GL name.
  std::unique_ptr<gl::Context> context;
  gl::Program program, resolve_program;
  gl::VertexArray vertex_array, resolve_array;
  gl::Buffer vertex_buffer, resolve_buffer;
  GLint view_projection_location = -1, light_location = -1;
  GLint resolve_size_location = -1, resolve_colour_location = -1;
  int resolve_samples = 0;  // what resolve_program was built for
  std::vector<std::unique_ptr<Target>> targets;
  Target* current = nullptr;
  Geometry geometry;
  Coverage coverage;
  std::vector<TileRect> rects;
  std::vector<Vertex> upload;
  std::vector<float> rect_vertices;
  std::size_t buffer_capacity = 0, resolve_capacity = 0;  // what the GL buffers hold
  View3dTimings timings;

  ~Impl() {
    std::string ignored;
    if (context) context->make_current(&ignored);
    targets.clear();
    resolve_buffer.reset();
    vertex_buffer.reset();
    resolve_array.reset();
    vertex_array.reset();
    resolve_program.reset();
    program.reset();
  }
};

View3dRenderer::View3dRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
View3dRenderer::~View3dRenderer() = default;

std::unique_ptr<View3dRenderer> View3dRenderer::create(std::string* error) {
  auto impl = std::make_unique<Impl>();
  impl->context = gl::Context::create(error);
  if (!impl->context) return nullptr;
  if (!impl->context->make_current(error)) return nullptr;
  impl->program = gl::build_program(v3d::kVertexShader, v3d::kFragmentShader, error);
  if (!impl->program) return nullptr;
  impl->view_projection_location = glGetUniformLocation(impl->program.get(), "u_view_projection");
  impl->light_location = glGetUniformLocation(impl->program.get(), "u_light");

  impl->vertex_array = gl::make_vertex_array();
  impl->vertex_buffer = gl::make_buffer();
  glBindVertexArray(impl->vertex_array.get());
  glBindBuffer(GL_ARRAY_BUFFER, impl->vertex_buffer.get());
  const auto stride = static_cast<GLsizei>(sizeof(Vertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(Vertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(Vertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(Vertex, colour)));

  impl->resolve_array = gl::make_vertex_array();
  impl->resolve_buffer = gl::make_buffer();
  glBindVertexArray(impl->resolve_array.get());
  glBindBuffer(GL_ARRAY_BUFFER, impl->resolve_buffer.get());
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
  glBindVertexArray(0);
  const std::string errors = gl::take_errors();
  if (!errors.empty()) {
    *error = "OpenGL set-up of the 3-D view failed: " + errors;
    return nullptr;
  }
  return std::unique_ptr<View3dRenderer>(new View3dRenderer(std::move(impl)));
}

std::string View3dRenderer::description() const { return impl_->context->description(); }

cairo_surface_t* View3dRenderer::image() const {
  return impl_->current ? impl_->current->surface.get() : nullptr;
}

const View3dTimings& View3dRenderer::timings() const { return impl_->timings; }

namespace {

// Draws the solids into the multisampled framebuffer, resolves the covered rectangles and
// reads those rows back into the layer. Rows come back top first: the projection is
// flipped upside down (and the front faces with it), so GL's bottom row is the picture's top.
bool draw_solids(View3dRenderer::Impl& s, Target& target, const Camera3d& camera,
                 std::string* error) {
  const Geometry& g = s.geometry;
  s.upload.clear();
  s.upload.insert(s.upload.end(), g.solids.vertices.begin(), g.solids.vertices.end());
  s.upload.insert(s.upload.end(), g.discs.vertices.begin(), g.discs.vertices.end());
  s.upload.insert(s.upload.end(), g.translucent.vertices.begin(), g.translucent.vertices.end());
  const auto solid_count = static_cast<GLsizei>(g.solids.vertices.size());
  const auto disc_count = static_cast<GLsizei>(g.discs.vertices.size());
  const auto translucent_count = static_cast<GLsizei>(g.translucent.vertices.size());
  const Crop crop = v3d::crop_for(s.rects, target.width_px, target.height_px);
  gl::FrameTargets* fb = framebuffers_for(target, crop, error);
  if (fb == nullptr) {
    *error = "3-D view: " + *error;
    return false;
  }

  glBindFramebuffer(GL_FRAMEBUFFER, fb->framebuffer.get());
  glViewport(0, 0, crop.width_px, crop.height_px);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(s.program.get());
  // Picture rows upside down (GL's first row is then the picture's top), then the crop:
  // clip x and y mapped so that the crop's pixels fill the framebuffer.
  Eigen::Matrix4d to_crop = Eigen::Matrix4d::Identity();
  const double sx = static_cast<double>(target.width_px) / crop.width_px;
  const double sy = static_cast<double>(target.height_px) / crop.height_px;
  to_crop(0, 0) = sx;
  to_crop(0, 3) = sx - 1.0 - 2.0 * crop.x0 / crop.width_px;
  to_crop(1, 1) = -sy;
  to_crop(1, 3) = sy - 1.0 - 2.0 * crop.y0 / crop.height_px;
  upload_uniform(s.view_projection_location, to_crop * camera.projection * camera.view);
  glFrontFace(GL_CW);  // the flip mirrors every triangle
  const Eigen::Vector3f light = Eigen::Vector3f(0.3f, -0.5f, 1.0f).normalized();
  glUniform3f(s.light_location, light.x(), light.y(), light.z());
  glBindVertexArray(s.vertex_array.get());
  glBindBuffer(GL_ARRAY_BUFFER, s.vertex_buffer.get());
  // Storage is reallocated only when the frame outgrows it.
  if (s.upload.size() > s.buffer_capacity) {
    s.buffer_capacity = s.upload.size() + s.upload.size() / 2;
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(s.buffer_capacity * sizeof(Vertex)),
                 nullptr, GL_DYNAMIC_DRAW);
  }
  glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(s.upload.size() * sizeof(Vertex)),
                  s.upload.data());

  // 1. Opaque solids, their back faces culled: every solid is closed, or open only at a
  // bottom that stands on the floor or inside another solid, and the camera is above.
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glDrawArrays(GL_TRIANGLES, 0, solid_count);
  glDisable(GL_CULL_FACE);
  // 2. Translucent discs (front faces), then translucent solids: inside faces first, then
  // the outside, without writing depth.
  if (disc_count + translucent_count > 0) {
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glDrawArrays(GL_TRIANGLES, solid_count, disc_count);
    if (translucent_count > 0) {
      glCullFace(GL_FRONT);
      glDrawArrays(GL_TRIANGLES, solid_count + disc_count, translucent_count);
      glCullFace(GL_BACK);
      glDrawArrays(GL_TRIANGLES, solid_count + disc_count, translucent_count);
    }
    glDisable(GL_CULL_FACE);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  glDisable(GL_DEPTH_TEST);
  glFrontFace(GL_CCW);

  // 3. Resolve the covered rectangles: two triangles each, in the crop's pixels.
  s.rect_vertices.clear();
  int row0 = target.height_px, row1 = 0;
  for (const TileRect& r : s.rects) {
    const float x0 = static_cast<float>(r.x0 - crop.x0), x1 = static_cast<float>(r.x1 - crop.x0);
    const float y0 = static_cast<float>(r.y0 - crop.y0), y1 = static_cast<float>(r.y1 - crop.y0);
    const float quad[12] = {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1};
    s.rect_vertices.insert(s.rect_vertices.end(), quad, quad + 12);
    row0 = std::min(row0, r.y0);
    row1 = std::max(row1, r.y1);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, fb->resolved_framebuffer.get());
  if (s.resolve_samples != fb->samples) {
    const std::string source = "#version 330 core\n#define SAMPLES " + std::to_string(fb->samples) +
                               v3d::kResolveFragmentShader;
    s.resolve_program = gl::build_program(v3d::kResolveVertexShader, source.c_str(), error);
    if (!s.resolve_program) return false;
    s.resolve_samples = fb->samples;
    s.resolve_size_location = glGetUniformLocation(s.resolve_program.get(), "u_size");
    s.resolve_colour_location = glGetUniformLocation(s.resolve_program.get(), "u_colour");
  }
  glUseProgram(s.resolve_program.get());
  glUniform2f(s.resolve_size_location, static_cast<float>(crop.width_px),
              static_cast<float>(crop.height_px));
  glUniform1i(s.resolve_colour_location, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, fb->colour.get());
  glBindVertexArray(s.resolve_array.get());
  glBindBuffer(GL_ARRAY_BUFFER, s.resolve_buffer.get());
  if (s.rect_vertices.size() > s.resolve_capacity) {
    s.resolve_capacity = s.rect_vertices.size() + s.rect_vertices.size() / 2;
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(s.resolve_capacity * sizeof(float)),
                 nullptr, GL_DYNAMIC_DRAW);
  }
  glBufferSubData(GL_ARRAY_BUFFER, 0,
                  static_cast<GLsizeiptr>(s.rect_vertices.size() * sizeof(float)),
                  s.rect_vertices.data());
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(s.rect_vertices.size() / 2));
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, 0);
  glBindVertexArray(0);

  // 4. Read the rows back (glReadPixels waits for the drawing to finish).
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fb->resolved_framebuffer.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glPixelStorei(GL_PACK_ROW_LENGTH, target.width_px);  // into the picture-wide layer
  if (row1 > row0) {
    const std::size_t at =
        (static_cast<std::size_t>(row0) * static_cast<std::size_t>(target.width_px) +
         static_cast<std::size_t>(crop.x0)) *
        4;
    glReadPixels(0, row0 - crop.y0, crop.width_px, row1 - row0, GL_BGRA, GL_UNSIGNED_BYTE,
                 target.layer_pixels.data() + at);
  }
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  const std::string errors = gl::take_errors();
  if (!errors.empty()) {
    *error = "3-D view: drawing failed: " + errors;
    return false;
  }
  return true;
}

}  // namespace

bool View3dRenderer::render(const Scene& scene, const View3dSettings& settings, int width_px,
                            int height_px, std::string* error) {
  Impl& s = *impl_;
  s.current = nullptr;
  s.timings = View3dTimings{};
  auto clock = std::chrono::steady_clock::now();
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192) {
    *error = "3-D view: image size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
             " out of range";
    return false;
  }
  if (!s.context->is_current() && !s.context->make_current(error)) return false;
  Target* target = nullptr;
  for (const auto& t : s.targets) {
    if (t->width_px == width_px && t->height_px == height_px && t->samples == settings.samples)
      target = t.get();
  }
  if (target == nullptr) {
    auto t = std::make_unique<Target>();
    t->width_px = width_px;
    t->height_px = height_px;
    t->samples = settings.samples;
    const int stride = cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, width_px);
    if (stride != 4 * width_px) {  // glReadPixels rows are exactly 4 * width bytes
      *error = "3-D view: Cairo stride differs from the GL row length";
      return false;
    }
    const std::size_t bytes =
        static_cast<std::size_t>(stride) * static_cast<std::size_t>(height_px);
    t->pixels.assign(bytes, 0);
    t->layer_pixels.assign(bytes, 0);
    t->surface.reset(cairo_image_surface_create_for_data(t->pixels.data(), CAIRO_FORMAT_RGB24,
                                                         width_px, height_px, stride));
    t->layer.reset(cairo_image_surface_create_for_data(t->layer_pixels.data(), CAIRO_FORMAT_ARGB32,
                                                       width_px, height_px, stride));
    if (!surface_ok(t->surface.get(), error) || !surface_ok(t->layer.get(), error)) return false;
    // The whole picture's framebuffers first: a sample count the driver lacks fails here.
    t->framebuffers.emplace_back();
    if (!gl::make_frame_targets(width_px, height_px, settings.samples, &t->framebuffers.back(),
                                error)) {
      *error = "3-D view: " + *error;
      return false;
    }
    target = t.get();
    s.targets.push_back(std::move(t));
  }

  const Camera3d camera = view3d_camera(scene, settings, width_px, height_px);
  Geometry& g = s.geometry;
  v3d::build(scene, settings, camera, g);
  Eigen::Matrix4f view_projection = (camera.projection * camera.view).cast<float>();
  s.coverage.reset(width_px, height_px);
  s.coverage.add(g.solids, view_projection);
  s.coverage.add(g.discs, view_projection);
  s.coverage.add(g.translucent, view_projection);
  s.coverage.rectangles(&s.rects);
  s.timings.geometry_s = seconds_since(&clock);

  // The floor, its unchanging part copied when the last frame had the same.
  cairo_surface_t* frame = target->surface.get();
  const StaticKey key = v3d::static_key(scene, camera);
  cairo_surface_flush(frame);
  if (target->has_static && target->static_key == key) {
    std::memcpy(target->pixels.data(), target->static_pixels.data(), target->pixels.size());
    cairo_surface_mark_dirty(frame);
  } else {
    ContextPtr cr = make_context(frame);
    v3d::draw_floor_static(cr.get(), scene, camera);
    cr.reset();
    cairo_surface_flush(frame);
    target->static_pixels = target->pixels;
    target->static_key = key;
    target->has_static = true;
  }
  {
    ContextPtr cr = make_context(frame);
    v3d::draw_floor_dynamic(cr.get(), scene, camera);
  }
  s.timings.floor_s = seconds_since(&clock);

  // The solids, over the floor where they are.
  if (!s.rects.empty()) {
    if (!draw_solids(s, *target, camera, error)) return false;
    s.timings.solids_s = seconds_since(&clock);
    cairo_surface_mark_dirty(target->layer.get());
    ContextPtr cr = make_context(frame);
    for (const TileRect& r : s.rects)
      cairo_rectangle(cr.get(), r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
    cairo_set_source_surface(cr.get(), target->layer.get(), 0, 0);
    cairo_fill(cr.get());
    s.timings.composite_s = seconds_since(&clock);
  }

  // Labels.
  {
    ContextPtr cr = make_context(frame);
    cairo_set_line_cap(cr.get(), CAIRO_LINE_CAP_ROUND);
    v3d::draw_labels(cr.get(), scene, settings, camera);
  }
  cairo_surface_flush(frame);
  if (!surface_ok(frame, error)) return false;
  s.timings.labels_s = seconds_since(&clock);
  s.current = target;
  return true;
}

}  // namespace slamlab::render
