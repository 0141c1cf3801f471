#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "app/progress.hpp"
#include "metrics/metrics.hpp"
#include "record/run_record.hpp"

namespace slamlab {

struct OutputOptions {
  bool frames = true;
  int every_steps = 1;  // frame interval; the record's landmark snapshots were taken at it
  int jobs = 2;
  int width_px = 1280;
  int height_px = 720;
  double ellipse_sigma = 3.0;
  double ellipse_magnification = 1.0;
  ProgressMode progress = ProgressMode::kAuto;
  bool view3d = false;           // also the OSMesa 3-D frames and figure
  std::string camera = "fixed";  // 3-D camera: fixed or follow
};

// Everything a finished run writes into out_dir: metrics.json, landmarks.csv,
// trajectory.csv, run.json (the record, for `slamlab render`), then frames, figures, plots,
// animation and report.html. Throws std::runtime_error when something cannot be written.
void write_run_outputs(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                       const OutputOptions& options, const std::string& out_dir);

// Only the pictures and report.html (what `slamlab render` and replays add to their own
// result files). Throws std::runtime_error when something cannot be written.
void render_outputs(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                    const OutputOptions& options, const std::string& out_dir);

// The frame interval for a run of `steps` steps: `requested` if > 0, else about 200 frames.
int frame_interval(int steps, int requested);

// The frames of a run of at most `steps` steps drawn every `requested` steps (0: about 200);
// more than input_checks::kMaxFrames is refused as a UsageError naming `key`, before any
// work.
void check_frame_count(std::uint64_t steps, int requested, const std::string& key);

}  // namespace slamlab
