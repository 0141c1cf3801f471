pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# Text layout of the PDF reports (render/pdf_document.hpp).
pkg_check_modules(PANGOCAIRO REQUIRED IMPORTED_TARGET pangocairo)
find_package(ZLIB REQUIRED)
# PNG: libdeflate for the higher levels and the checksums (render/png_writer.hpp).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)

slamlab_library(render INCLUDE_ROOT ${PROJECT_SOURCE_DIR}
  SOURCES animation.cpp cairo_util.cpp draw_scene.cpp legend.cpp plot.cpp plots.cpp png_writer.cpp
          polyline.cpp
          montecarlo_report.cpp pdf_document.cpp render.cpp report.cpp report_pdf.cpp run_view.cpp scene.cpp stage_animation.cpp stage_figures.cpp
          stage_frames.cpp style.cpp surfaces.cpp view.cpp
  PUBLIC_DEPS slamlab::core slamlab::record slamlab::metrics
  PRIVATE_DEPS slamlab::io PkgConfig::CAIRO PkgConfig::PANGOCAIRO PkgConfig::LIBDEFLATE ZLIB::ZLIB nlohmann_json::nlohmann_json Threads::Threads)
# The headers of render/ that use Cairo types need its include path in their users too
# (tests and benchmarks draw through them).
target_include_directories(slamlab_render PUBLIC ${CAIRO_INCLUDE_DIRS})
target_compile_definitions(slamlab_render PRIVATE SLAMLAB_VERSION="${PROJECT_VERSION}")

# ---- The 3-D view (OpenGL off-screen). OSMesa where Mesa still ships it; an EGL surfaceless
# context otherwise (Mesa 25.1 removed OSMesa). Chosen once, at configure time.
set(SLAMLAB_GL_BACKEND auto CACHE STRING "Off-screen OpenGL for the 3-D view: auto (OSMesa if found, else EGL), osmesa or egl")
set_property(CACHE SLAMLAB_GL_BACKEND PROPERTY STRINGS auto osmesa egl)
if(SLAMLAB_GL_BACKEND STREQUAL "auto" OR SLAMLAB_GL_BACKEND STREQUAL "osmesa")
  if(SLAMLAB_GL_BACKEND STREQUAL "osmesa")
    pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  else()
    pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
  endif()
endif()
if(OSMESA_FOUND)
  set(slamlab_gl_backend_used osmesa)
  target_sources(slamlab_render PRIVATE view3d/gl_context_osmesa.cpp)
  # libOSMesa exports the gl* entry points itself: link it alone, not libGL as well.
  target_link_libraries(slamlab_render PRIVATE PkgConfig::OSMESA)
elseif(SLAMLAB_GL_BACKEND STREQUAL "auto" OR SLAMLAB_GL_BACKEND STREQUAL "egl")
  pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl opengl)
  set(slamlab_gl_backend_used egl)
  target_sources(slamlab_render PRIVATE view3d/gl_context_egl.cpp)
  target_link_libraries(slamlab_render PRIVATE PkgConfig::EGL)
else()
  message(FATAL_ERROR "SLAMLAB_GL_BACKEND must be auto, osmesa or egl (is '${SLAMLAB_GL_BACKEND}')")
endif()
message(STATUS "slamlab 3-D view: OpenGL through ${slamlab_gl_backend_used}")
target_sources(slamlab_render PRIVATE
  view3d/camera.cpp view3d/coverage.cpp view3d/floor.cpp view3d/geometry.cpp view3d/gl_objects.cpp
  view3d/labels.cpp view3d/mesh.cpp view3d/renderer.cpp view3d/run_view3d.cpp view3d/solids.cpp)
target_compile_definitions(slamlab_render PRIVATE GL_GLEXT_PROTOTYPES)
