#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/commands.hpp"
#include "app/export_files.hpp"
#include "app/outputs.hpp"
#include "app/replay_command.hpp"
#include "app/scenario_setup.hpp"
#include "core/estimator_registry.hpp"
#include "io/input_checks.hpp"
#include "metrics/metrics.hpp"
#include "results/record_io.hpp"
#include "results/results.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace slamlab {

int validate_command(const std::string& scenario_path) {
  const Scenario s = load_scenario(scenario_path);
  std::string filters;
  for (const std::string& f : s.filters) filters += (filters.empty() ? "" : ",") + f;
  std::printf("%s: ok (%s, %zu landmarks, %zu waypoints, filters %s)\n", scenario_path.c_str(),
              problem_name(s.problem), s.sim.landmarks.size(), s.sim.path.waypoints_m.size(),
              filters.c_str());
  return 0;
}

int render_command(const RenderArgs& args) {
  const std::filesystem::path path = std::filesystem::path(args.out_dir) / "run.json";
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw UsageError(path.string() + ": cannot read (is this the folder of a finished run?)");
  std::ostringstream text;
  text << in.rdbuf();
  RunRecord record;
  try {
    record = record_from_json(text.str(), path.string());
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  std::vector<FilterMetrics> metrics;
  for (const FilterTrack& track : record.filters) metrics.push_back(compute_metrics(record, track));
  OutputOptions out;
  out.frames = !args.no_frames;
  out.every_steps = args.every > 0 ? args.every : record.snapshot_every;
  if (out.frames) {
    check_frame_count(static_cast<std::uint64_t>(record.step_count()), out.every_steps,
                      args.every > 0 ? "--every" : path.string() + ": snapshot_every");
  }
  out.jobs = args.jobs;
  out.progress = args.progress;
  // Drawn beside copies of the folder's results, then exchanged with the folder whole.
  OutputFolder folder(args.out_dir);
  folder.keep_results();
  render_outputs(record, metrics, out, folder.staging());
  folder.commit();
  std::printf("%s: drawn again from %s\n", record.scenario_name.c_str(), path.c_str());
  return 0;
}

int run_command(const RunArgs& args) {
  const Scenario scenario = load_with_overrides(args.scenario_path, args.filters, args.seed);
  if (args.camera_given && !(args.view3d || scenario.render.view3d)) {
    throw UsageError("--camera " + args.camera +
                     " places the 3-D view's camera: give --view3d too (or render.view3d in " +
                     args.scenario_path + ")");
  }
  const std::string out_dir = output_dir_for(scenario, args.out_dir);
  if (!args.no_frames) {
    check_frame_count(*input_checks::step_count(scenario.sim.duration_s, scenario.sim.dt_s),
                      args.every > 0 ? args.every : scenario.render.every_steps,
                      args.every > 0 ? "--every" : scenario.source_path + ": render.every");
  }
  OutputFolder folder(out_dir);
  if (!args.save_log.empty()) check_output_file(args.save_log, "--save-log");
  Progress progress(args.progress, "estimating");

  int every = 1;
  RunRecord record = simulate_and_estimate(
      scenario, args.every > 0 ? args.every : scenario.render.every_steps,
      [&](int done, int total) { progress.update(done, total); }, &every);
  progress.finish();
  record.command_line = args.command_line;
  if (!args.save_log.empty()) {
    save_run_log(args.save_log, record,
                 estimator_setup(scenario.sim, scenario.problem, scenario.unscented));
  }

  std::vector<FilterMetrics> metrics;
  for (const FilterTrack& track : record.filters) metrics.push_back(compute_metrics(record, track));
  OutputOptions out;
  out.frames = !args.no_frames;
  out.html = !args.pdf_only;
  out.pdf = !args.no_pdf;
  out.every_steps = every;
  out.jobs = args.jobs;
  out.width_px = scenario.render.width_px;
  out.height_px = scenario.render.height_px;
  out.ellipse_sigma = scenario.render.ellipse_sigma;
  out.ellipse_magnification = scenario.render.ellipse_magnification;
  out.progress = args.progress;
  out.view3d = args.view3d || scenario.render.view3d;
  out.camera = args.camera;
  write_run_outputs(record, metrics, out, folder.staging());
  write_exports(record, estimator_setup(scenario.sim, scenario.problem, scenario.unscented),
                args.exports, folder.staging());
  folder.commit();

  for (const FilterMetrics& m : metrics) {
    if (m.status != TrackStatus::kOk) {
      std::fprintf(stderr, "slamlab: %s diverged at step %d: %s\n", m.name.c_str(), m.diverged_step,
                   m.reason.c_str());
    }
  }
  std::printf("%s: %d steps, results in %s\n", scenario.name.c_str(), record.step_count(),
              out_dir.c_str());
  return 0;
}

}  // namespace slamlab
