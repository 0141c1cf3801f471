#include "app/outputs.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "app/commands.hpp"
#include "io/input_checks.hpp"
#include "render/render.hpp"
#include "results/record_io.hpp"
#include "results/results.hpp"

namespace slamlab {

namespace {
constexpr int kAutomaticFrames = 200;
}  // namespace

void check_frame_count(std::uint64_t steps, int requested, const std::string& key) {
  if (requested <= 0) return;
  const std::uint64_t frames = steps / static_cast<std::uint64_t>(requested) + 1;
  if (frames > input_checks::kMaxFrames) {
    throw UsageError(key + ": expected at most " + std::to_string(input_checks::kMaxFrames) +
                     " frames, found " + std::to_string(frames) + " (a frame every " +
                     std::to_string(requested) + " of " + std::to_string(steps) + " steps)");
  }
}

int frame_interval(int steps, int requested) {
  if (requested > 0) return requested;
  return std::max(1, (steps + kAutomaticFrames / 2) / kAutomaticFrames);
}

void write_run_outputs(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                       const OutputOptions& options, const std::string& out_dir) {
  write_results(record, metrics, out_dir);
  write_file_atomically((std::filesystem::path(out_dir) / "run.json").string(),
                        record_to_json(record));
  render_outputs(record, metrics, options, out_dir);
}

void render_outputs(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                    const OutputOptions& options, const std::string& out_dir) {
  render::RenderOptions r;
  r.width_px = options.width_px;
  r.height_px = options.height_px;
  r.every_steps = options.every_steps;
  r.ellipse_sigma = options.ellipse_sigma;
  r.ellipse_magnification = options.ellipse_magnification;
  r.jobs = options.jobs;
  r.frames = options.frames;
  r.animation = options.frames;
  r.view3d = options.view3d;
  r.camera = options.camera;
  // One bar per stage ("frames ekf", "report", ...), each closed when the next begins.
  std::unique_ptr<Progress> bar;
  std::string stage_shown;
  r.progress = [&](const std::string& stage, int done, int total) {
    if (stage != stage_shown) {
      if (bar) bar->finish();
      bar = std::make_unique<Progress>(options.progress, stage);
      stage_shown = stage;
    }
    bar->update(done, total);
  };
  const render::RenderResult result = render::render_run(record, metrics, r, out_dir);
  if (bar) bar->finish();
  for (const std::string& note : result.notes)
    std::fprintf(stderr, "slamlab: note: %s\n", note.c_str());
  if (!result.ok) throw std::runtime_error(result.error);
}

}  // namespace slamlab
