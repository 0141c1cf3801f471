#pragma once

// The rendering entry point the app calls: frames, figures, plots, animation and the
// HTML report of one run, all read from the run record and the metrics.

#include <functional>
#include <string>
#include <vector>

#include "metrics/metrics.hpp"
#include "record/run_record.hpp"

namespace slamlab::render {

struct RenderOptions {
  int width_px = 1280, height_px = 720;
  int every_steps = 0;  // 0: automatic, about 200 frames per filter
  double ellipse_sigma = 3.0;
  double ellipse_magnification = 1.0;  // printed on the figure when != 1
  int jobs = 1;                        // PNG encoding threads
  bool frames =
      true;  // false for --no-frames: no frames, no animation (figures/plots/report still written)
  bool animation = true;  // mp4 + gif via ffmpeg when available
  bool html = true;       // report.html (--pdf-only: false)
  bool pdf = true;        // report.pdf (--no-pdf: false)
  // Called as work proceeds, e.g. ("frames ekf", 17, 201); serialized (never two calls at
  // once) but possibly from a worker thread. May be empty.
  std::function<void(const std::string& stage, int done, int total)> progress;

  // Additions.
  double animation_fps = 20.0;
  std::string date_text;               // report date; empty: now, UTC (RunRecord has no date)
  std::string ffmpeg_path;             // empty: "ffmpeg" searched on PATH; "none": never
  int report_player_max_frames = 100;  // frames embedded in the report's player
  int report_player_width_px = 640;    // player frames are redrawn at this width
  long report_video_limit_bytes = 4L * 1024 * 1024;  // larger mp4s are linked, not embedded

  // The 3-D view (--view3d, render.view3d): frames3d/<filter>/frame_*.png at the steps of the
  // 2-D frames, figures/<filter>_3d.png, a second player and animation_<filter>_3d.mp4/.gif
  // in the report. When OpenGL fails (no context, shaders, framebuffer), everything else is
  // still written, the report says the 3-D view is missing, and the result is ok = false
  // with the reason in error.
  bool view3d = false;
  std::string camera = "fixed";  // "fixed": the whole workspace; "follow": the robot
  double view3d_heading_scale_m_per_rad =
      0.0;                 // ellipsoid height per radian of heading; 0: from the run
  int view3d_samples = 4;  // multisampling (llvmpipe offers at most 4)
};

struct RenderResult {
  bool ok = true;
  std::string error;
  std::vector<std::string> notes;  // e.g. "ffmpeg not found: no animation"
};

RenderResult render_run(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                        const RenderOptions& options, const std::string& out_dir);

}  // namespace slamlab::render
