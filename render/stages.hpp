#pragma once

// The stages of render_run: frames, figures, plots, animation (started as frames finish,
// in the background), report. Each takes what it needs explicitly and hands its products to the
// later ones. Every file goes to a temporary name and is renamed when complete; the report is last.
// Internal to render/.

#include <cairo.h>

#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "metrics/metrics.hpp"
#include "record/run_record.hpp"
#include "render/render.hpp"
#include "render/report.hpp"
#include "render/run_view.hpp"
#include "render/scene.hpp"

namespace slamlab::render {

// options.progress, serialized: stages call it from worker threads.
class Progress {
 public:
  explicit Progress(const RenderOptions& options) : options_(options) {}
  void operator()(const std::string& stage, int done, int total);

 private:
  const RenderOptions& options_;
  std::mutex mutex_;
};

// A stage that fails the run returns false with the reason in *error.

// The frames of every view: per view (parallel to `views`), per estimator, the frame files
// written, in order.
using FrameFiles = std::vector<std::vector<std::vector<std::filesystem::path>>>;

// Called by the frames stage, from any of its threads, once all the frames of one view
// (index into `views`) and estimator are written.
using FramesComplete = std::function<void(std::size_t view, std::size_t estimator)>;

// Called by the frames stage, from any of its threads, exactly once for every frame of a
// sequence (index into its FrameFiles list): with the frame's full-size image once its PNG is
// written, or with null when it was not drawn. May block (the video encoder is behind).
using FramePixels = std::function<void(std::size_t view, std::size_t estimator, std::size_t index,
                                       cairo_surface_t* image)>;

// frames/<estimator>/frame_*.png (and frames3d/ for the 3-D view), spread over options.jobs
// threads; also the report player's frames and steps into report->filters. A view that
// fails (OpenGL) turns off and the others go on. *frames is filled before any frame is drawn.
bool render_frames(const RunRecord& record, const RenderOptions& options,
                   const SceneOptions& scene_options, const std::filesystem::path& out,
                   const std::vector<std::unique_ptr<RunView>>& views, Progress& progress,
                   FrameFiles* frames, ReportInput* report, std::string* error,
                   const FramesComplete& complete = {}, const FramePixels& pixels = {});

// figures/<estimator>.* of each view, and figures/comparison.* where the view draws one.
bool render_figures(const RunRecord& record, const SceneOptions& scene_options,
                    const std::filesystem::path& figures,
                    const std::vector<std::unique_ptr<RunView>>& views, Progress& progress,
                    ReportInput* report, std::string* error);

// figures/errors_*, nees_*, landmarks_* (PNG and SVG) per estimator and compared.
bool render_plots(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                  const std::filesystem::path& figures, Progress& progress, ReportInput* report,
                  std::string* error);

// animation_<estimator><suffix>.mp4 and .gif of every view that drew frames, by ffmpeg in
// the background: frame() hands each frame's pixels to the sequence's ffmpeg while the
// frames are drawn (no PNG decoded again); start() when one sequence's frames are written
// reads the PNG files instead for a sequence that got no pixels; finish() before the
// report. What went wrong goes to the notes and to the report's video notes, never fails
// the run.
class Animations {
 public:
  Animations(const RunRecord& record, const RenderOptions& options, std::filesystem::path out,
             const std::vector<std::unique_ptr<RunView>>& views, const FrameFiles& frames);
  ~Animations();
  // Thread-safe; see FramePixels. Frames come in any order: a few drawn ahead of the next
  // one ffmpeg needs are held (copied), and the threads drawing further ahead wait.
  void frame(std::size_t view, std::size_t estimator, std::size_t index, cairo_surface_t* image);
  // Thread-safe.
  void start(std::size_t view, std::size_t estimator);
  // Waits for every ffmpeg started; fills the report's videos and notes. Sequences of a
  // view that failed meanwhile are dropped.
  void finish(Progress& progress, ReportInput* report, std::vector<std::string>* notes);

 private:
  struct Sequence;
  const RunRecord& record_;
  const RenderOptions& options_;
  std::filesystem::path out_;
  const std::vector<std::unique_ptr<RunView>>& views_;
  const FrameFiles& frames_;
  std::string ffmpeg_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<Sequence>> sequences_;  // view-major, as frames
};

}  // namespace slamlab::render
