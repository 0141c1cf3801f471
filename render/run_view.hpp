#pragma once

// The two views of a run behind one interface, so that the frames, figures and animation
// stages (stages.hpp) treat them alike: the 2-D map drawn by Cairo and the 3-D perspective
// drawn by OpenGL. Internal to render/.

#include <cairo.h>

#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "record/run_record.hpp"
#include "render/render.hpp"
#include "render/report.hpp"
#include "render/scene.hpp"

namespace slamlab::render {

// What differs between the views in file names and words.
struct ViewNames {
  std::string frames_dir;    // "frames", "frames3d"
  std::string file_suffix;   // "", "_3d": animation_<estimator><suffix>.mp4
  std::string stage_suffix;  // "", "3d": progress stages "frames3d ekf", "animation3d ekf"
  std::string video_word;    // "video", "3-D video": "No 3-D video: ..."
};

// Picture sizes: the full frame and the report player's smaller one.
struct FrameSize {
  int width_px = 1280, height_px = 720;
  int player_width_px = 640, player_height_px = 360;
};
FrameSize frame_size(const RenderOptions& options);

// Draws one view's pictures on one thread (the 3-D view holds a GL context, which is
// current on one thread only).
class ViewPainter {
 public:
  // kViewFailed: this view cannot draw (OpenGL failed); the others go on. kWriteFailed: a
  // file could not be written, which fails the whole run.
  enum class Status { kOk, kViewFailed, kWriteFailed };
  virtual ~ViewPainter() = default;
  // Receives a frame's full-size image once its PNG is written (for the video, fed from
  // memory); may block while the video encoder is behind.
  using Pixels = std::function<void(cairo_surface_t* image)>;
  // The frame at full size to the PNG at path, then to pixels when it is set; with player
  // non-null also the report player's frame (PNG bytes at the player's size).
  virtual Status frame(const Scene& scene, const std::string& path, std::string* player_png,
                       std::string* error, const Pixels& pixels) = 0;
  // The final figure of `what` (an estimator's name, or "all filters") to figures_dir/base
  // plus the view's extensions; fills the report image and its caption.
  virtual Status figure(const Scene& scene, const std::string& figures_dir, const std::string& base,
                        const std::string& what, ReportImage* image, std::string* error) = 0;
};

class RunView {
 public:
  RunView(ViewKind kind, ViewNames names) : kind_(kind), names_(std::move(names)) {}
  virtual ~RunView() = default;
  RunView(const RunView&) = delete;
  RunView& operator=(const RunView&) = delete;

  ViewKind kind() const { return kind_; }
  const ViewNames& names() const { return names_; }
  // Whether the view draws one figure of all estimators together when several ran.
  virtual bool has_comparison_figure() const = 0;
  // A painter for the calling thread; null with the reason when the view cannot draw.
  virtual std::unique_ptr<ViewPainter> make_painter(std::string* error) const = 0;
  // The calling (main) thread's painter, made on first use and kept for the figures after
  // the frames; null once the view failed.
  ViewPainter* main_painter();

  // The view turns off at its first failure, keeping the first reason; thread-safe.
  void fail(const std::string& reason);
  bool failed() const;
  std::string failure() const;

 private:
  ViewKind kind_;
  ViewNames names_;
  std::unique_ptr<ViewPainter> main_painter_;
  mutable std::mutex mutex_;
  bool failed_ = false;
  std::string failure_;
};

// The 2-D map (Cairo): frames, and figures as PNG, SVG and PDF.
std::unique_ptr<RunView> make_map_view(const RenderOptions& options);

// The 3-D perspective (OpenGL) with its run-wide settings; `camera` already checked.
// Fills the report's heading scale.
std::unique_ptr<RunView> make_perspective_view(const RunRecord& record,
                                               const RenderOptions& options,
                                               const SceneOptions& scene_options,
                                               ReportView3d* report);

}  // namespace slamlab::render
