#include "render/render.hpp"

#include "io/atomic_file.hpp"

#include <chrono>
#include <ctime>
#include <filesystem>

#include "render/png_writer.hpp"
#include "render/report.hpp"
#include "render/report_pdf.hpp"
#include "render/run_view.hpp"
#include "render/stages.hpp"
#include "render/view3d.hpp"

#ifndef SLAMLAB_VERSION
#define SLAMLAB_VERSION "unknown"
#endif

namespace slamlab::render {

namespace {

namespace fs = std::filesystem;

std::string now_utc() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[64];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", &utc);
  return text;
}

// The options render_run refuses, with the reason; empty when they are fine.
std::string check_options(const RenderOptions& options) {
  if (options.width_px < 64 || options.height_px < 64)
    return "image size too small (at least 64x64 px)";
  CameraMode camera_mode = CameraMode::kFixed;
  if (options.view3d && !parse_camera_mode(options.camera, &camera_mode)) {
    return "camera must be \"fixed\" or \"follow\", not \"" + options.camera + "\"";
  }
  if (options.view3d && (options.view3d_samples < 1 || options.view3d_samples > 64)) {
    return "view3d_samples must be 1 to 64";
  }
  return "";
}

ReportInput report_input(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                         const RenderOptions& options) {
  ReportInput report;
  report.record = &record;
  report.metrics = &metrics;
  report.filters.resize(record.filters.size());
  report.version = SLAMLAB_VERSION;
  report.date_text = options.date_text.empty() ? now_utc() : options.date_text;
  report.ellipse_sigma = options.ellipse_sigma;
  report.ellipse_magnification = options.ellipse_magnification;
  report.frames_drawn = options.frames;
  report.view3d.requested = options.view3d;
  report.view3d.camera = options.camera;
  return report;
}

}  // namespace

RenderResult render_run(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                        const RenderOptions& options, const std::string& out_dir) {
  RenderResult result;
  auto fail = [&](const std::string& error) {
    result.ok = false;
    result.error = error;
    return result;
  };
  std::string error = check_options(options);
  if (!error.empty()) return fail(error);
  const fs::path out(out_dir);
  const fs::path figures = out / "figures";
  for (const fs::path& dir : {out, figures}) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
      return fail("cannot create directory " + dir.string() + (ec ? ": " + ec.message() : ""));
  }

  Progress progress(options);
  const SceneOptions scene_options{options.ellipse_sigma, options.ellipse_magnification};
  ReportInput report = report_input(record, metrics, options);
  // The views; a failure of the 3-D one (OpenGL) turns it off and everything else is still
  // written.
  std::vector<std::unique_ptr<RunView>> views;
  views.push_back(make_map_view(options));
  if (options.view3d)
    views.push_back(make_perspective_view(record, options, scene_options, &report.view3d));

  // The animations are fed each frame from memory as it is drawn, so ffmpeg works beside
  // the frames, the figures and the plots.
  FrameFiles frames;
  const bool animate = options.frames && options.animation && !record.filters.empty();
  Animations animations(record, options, out, views, frames);
  FramesComplete complete;
  FramePixels pixels;
  if (animate) {
    complete = [&animations](std::size_t v, std::size_t f) { animations.start(v, f); };
    pixels = [&animations](std::size_t v, std::size_t f, std::size_t i, cairo_surface_t* image) {
      animations.frame(v, f, i, image);
    };
  }
  if (options.frames && !render_frames(record, options, scene_options, out, views, progress,
                                       &frames, &report, &error, complete, pixels)) {
    return fail(error);
  }
  if (!render_figures(record, scene_options, figures, views, progress, &report, &error))
    return fail(error);
  if (!render_plots(record, metrics, figures, progress, &report, &error)) return fail(error);
  if (animate) animations.finish(progress, &report, &result.notes);
  std::string view_error;  // only the 3-D view can fail
  for (const std::unique_ptr<RunView>& view : views) {
    if (!view->failed()) continue;
    view_error = view->failure();
    report.view3d.unavailable = view_error;
    result.notes.push_back("3-D view not drawn: " + view_error);
  }

  // The report, written last and atomically.
  report.notes = result.notes;
  progress("report", 0, 1);
  if (options.html &&
      !write_file_atomically((out / "report.html").string(), report_html(report), &error))
    return fail(error);
  if (options.pdf) {
    const FrameSize size = frame_size(options);
    const std::string pdf =
        report_pdf(report, scene_options, size.width_px, size.height_px, &error);
    if (pdf.empty()) return fail("cannot write " + (out / "report.pdf").string() + ": " + error);
    if (!write_file_atomically((out / "report.pdf").string(), pdf, &error)) return fail(error);
  }
  progress("report", 1, 1);
  if (!view_error.empty()) {
    // Everything else is written; the caller still learns that the 3-D view is missing.
    result.ok = false;
    result.error = "3-D view: " + view_error;
  }
  return result;
}

}  // namespace slamlab::render
