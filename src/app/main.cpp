// The slamlab command: argument parsing and dispatch. Exit status: 0 done, 2 bad input,
// 1 anything else that stopped the work (shared/spec/cli.md).
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <map>

#include "app/commands.hpp"
#include "app/export_files.hpp"
#include "app/graph_command.hpp"
#include "app/replay_command.hpp"
#include "core/estimator_registry.hpp"
#include "scenario/scenario.hpp"

namespace {

// The command line as typed, less --shard K/N: every shard of a series records the one
// command line that a single process would.
std::string joined_command_line(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--shard" && i + 1 < argc) {
      ++i;
      continue;
    }
    if (arg.rfind("--shard=", 0) == 0) continue;
    if (!line.empty()) line += ' ';
    line += arg;
  }
  return line;
}

const std::map<std::string, slamlab::ProgressMode> kProgressModes{
    {"auto", slamlab::ProgressMode::kAuto},
    {"always", slamlab::ProgressMode::kAlways},
    {"never", slamlab::ProgressMode::kNever}};

}  // namespace

int main(int argc, char** argv) {
  using namespace slamlab;
  // The filters' temporaries (a covariance-sized matrix or two per update) are freed and
  // allocated again every step; glibc would hand them back to the system and page-fault them
  // in anew each time, which cost 70 % of a dense EKF step at 200 landmarks (`slamlab bench
  // --dense`, bench/README.md). Keeping up to 256 MiB of freed memory avoids it; blocks of
  // 64 MiB and more (the covariance of a large map) are still mapped and unmapped whole.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  CLI::App app{"slamlab " SLAMLAB_VERSION
               ": simulate a mobile robot among point landmarks, estimate its pose (and the map)\n"
               "with an EKF or a UKF, and turn the run into figures, frames and a report."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(SLAMLAB_VERSION));
  std::string filter_names;
  for (const std::string& n : estimator_names())
    filter_names += (filter_names.empty() ? "" : ",") + n;
  // The estimators, one line each, under every command's --help.
  std::string estimators_help = "Estimators:";
  for (const EstimatorInfo& info : estimator_registry()) {
    std::string problems;
    for (const Problem p : info.problems)
      problems += (problems.empty() ? "" : ", ") + std::string(problem_name(p));
    estimators_help += "\n  " + info.name +
                       std::string(info.name.size() < 10 ? 10 - info.name.size() : 1, ' ') +
                       info.description + " (" + problems + ")";
  }
  app.footer(estimators_help);

  RunArgs run;
  auto* run_cmd = app.add_subcommand("run",
                                     "Simulate a scenario once, run every estimator on the "
                                     "same noise draws, write results, figures and report");
  run_cmd->add_option("scenario", run.scenario_path, "Scenario file (JSON)")->required();
  run_cmd->add_option("--out", run.out_dir, "Output folder (default out/<scenario name>)");
  run_cmd
      ->add_option("--filters", run.filters,
                   "Estimators to run, comma separated (" + filter_names + ")")
      ->delimiter(',');
  run_cmd->add_option("--seed", run.seed, "Seed of every random draw (overrides the scenario)");
  run_cmd->add_flag("--no-frames", run.no_frames, "Do not draw the PNG frame sequence");
  auto* run_pdf_only =
      run_cmd->add_flag("--pdf-only", run.pdf_only, "Write report.pdf but not report.html");
  run_cmd->add_flag("--no-pdf", run.no_pdf, "Write report.html but not report.pdf")
      ->excludes(run_pdf_only);
  run_cmd
      ->add_option("--every", run.every, "Draw a frame every K steps (default: about 200 frames)")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--save-log", run.save_log,
                      "Also write the run's commands, sightings and true poses as a slamlab log "
                      "(read back by 'slamlab replay log FILE')");
  run_cmd
      ->add_option("--export", run.exports,
                   "Also write OUT/export/<filter>.tum (TUM trajectories: timestamp tx ty tz qx qy "
                   "qz qw) and/or OUT/export/run.g2o (the run's odometry and sightings): tum,g2o")
      ->delimiter(',')
      ->check(CLI::IsMember(export_formats()));
  run_cmd->add_flag("--view3d", run.view3d,
                    "Also draw the 3-D view (OSMesa): frames3d/, figures/<filter>_3d.png, report");
  CLI::Option* camera =
      run_cmd
          ->add_option("--camera", run.camera,
                       "3-D camera: fixed (whole workspace) or follow; with --view3d")
          ->check(CLI::IsMember({"fixed", "follow"}));
  run_cmd->add_option("--jobs", run.jobs, "Threads for encoding frames")->check(CLI::Range(1, 256));
  run_cmd->add_option("--progress", run.progress, "Progress on stderr: auto, always or never")
      ->transform(CLI::CheckedTransformer(kProgressModes, CLI::ignore_case));

  std::string validate_path;
  auto* validate_cmd = app.add_subcommand("validate", "Check a scenario file without running it");
  validate_cmd->add_option("scenario", validate_path, "Scenario file (JSON)")->required();

  MonteCarloArgs mc;
  auto* mc_cmd = app.add_subcommand("montecarlo",
                                    "Repeat a run with seeds seed, seed+1, ... and "
                                    "report statistics across runs");
  mc_cmd->add_option("scenario", mc.scenario_path, "Scenario file (JSON)")->required();
  mc_cmd->add_option("--runs", mc.runs, "Number of runs")
      ->required()
      ->check(CLI::Range(1, 1000000));
  mc_cmd->add_option("--jobs", mc.jobs, "Runs in parallel")->check(CLI::Range(1, 256));
  mc_cmd->add_option("--out", mc.out_dir, "Output folder (default out/<scenario name>)");
  mc_cmd->add_option("--filters", mc.filters, "Estimators to run, comma separated")->delimiter(',');
  mc_cmd->add_option("--seed", mc.seed, "First seed (overrides the scenario)");
  mc_cmd->add_option("--progress", mc.progress, "Progress on stderr: auto, always or never")
      ->transform(CLI::CheckedTransformer(kProgressModes, CLI::ignore_case));
  mc_cmd->add_option("--shard", mc.shard,
                     "K/N: run only the K-th of N parts of the seeds and write "
                     "montecarlo_part_K_of_N.json into --out, for 'slamlab merge'");

  SweepArgs sweep;
  auto* sweep_cmd = app.add_subcommand(
      "sweep",
      "Vary one scenario key (or two, a grid) over a list or range of values; a Monte Carlo "
      "series of the same seeds per value; table, plots and report");
  sweep_cmd->add_option("scenario", sweep.scenario_path, "Scenario file (JSON)")->required();
  sweep_cmd
      ->add_option("--vary", sweep.vary,
                   "KEY=VALUES: KEY a JSON path into the scenario (sensor.max_range, "
                   "sensor.noise_std[0], particles.count); VALUES a list a,b,c, a range "
                   "start:stop:count or log:start:stop:count (both ends included). Twice: a grid")
      ->required()
      ->allow_extra_args(false);  // one KEY=VALUES per --vary, so the scenario may follow
  sweep_cmd->add_option("--runs", sweep.runs, "Runs per value (seeds seed, seed+1, ...)")
      ->required()
      ->check(CLI::Range(1, 1000000));
  sweep_cmd->add_option("--jobs", sweep.jobs, "Runs in parallel")->check(CLI::Range(1, 256));
  sweep_cmd->add_option("--out", sweep.out_dir,
                        "Output folder (default out/<scenario name>-sweep)");
  sweep_cmd->add_option("--filters", sweep.filters, "Estimators to run, comma separated")
      ->delimiter(',');
  sweep_cmd->add_option("--seed", sweep.seed, "First seed (overrides the scenario)");
  sweep_cmd->add_option("--progress", sweep.progress, "Progress on stderr: auto, always or never")
      ->transform(CLI::CheckedTransformer(kProgressModes, CLI::ignore_case));
  sweep_cmd->add_option("--shard", sweep.shard,
                        "K/N: run only the K-th of N parts of the (value, seed) runs and write "
                        "sweep_part_K_of_N.json into --out, for 'slamlab merge'");

  std::vector<std::string> merge_parts;
  std::string merge_out;
  auto* merge_cmd = app.add_subcommand(
      "merge",
      "Combine the part files of 'montecarlo --shard' or 'sweep --shard' (all N shards) into "
      "exactly the files one process writes");
  merge_cmd->add_option("parts", merge_parts, "Part files (*_part_K_of_N.json)")->required();
  merge_cmd->add_option("--out", merge_out, "Output folder")->required();

  RenderArgs render;
  auto* render_cmd = app.add_subcommand(
      "render",
      "Draw frames, figures, plots and the report again from a finished run's folder "
      "(its run.json), without simulating");
  render_cmd->add_option("out", render.out_dir, "Output folder of a finished run")->required();
  render_cmd->add_flag("--no-frames", render.no_frames, "Do not draw the PNG frame sequence");
  render_cmd
      ->add_option("--every", render.every,
                   "Frame every K steps (default: the interval the run recorded)")
      ->check(CLI::PositiveNumber);
  render_cmd->add_option("--jobs", render.jobs, "Threads for encoding frames")
      ->check(CLI::Range(1, 256));
  render_cmd->add_option("--progress", render.progress, "Progress on stderr: auto, always or never")
      ->transform(CLI::CheckedTransformer(kProgressModes, CLI::ignore_case));

  BenchArgs bench;
  auto* bench_cmd = app.add_subcommand(
      "bench",
      "Time one SLAM step (predict plus an update with K sightings) with N landmarks "
      "mapped; prints one JSON object");
  bench_cmd->add_option("--filter", bench.filter, "Estimator (" + filter_names + ")");
  bench_cmd->add_option("--landmarks", bench.landmarks, "Landmarks already mapped (N)")
      ->check(CLI::Range(1, 20000));
  bench_cmd->add_option("--visible", bench.visible, "Sightings per update (K)")
      ->check(CLI::Range(0, 1000));
  bench_cmd->add_option("--steps", bench.steps, "Steps to time (default: from N)")
      ->check(CLI::Range(1, 1000000));
  bench_cmd->add_flag("--dense", bench.dense,
                      "Update the whole covariance every step (no compressed filter)");

  // `replay mrclam DATASET_DIR ...` and `replay log FILE ...` (src/app/replay_command.cpp).
  ReplayArgs replay;
  CLI::App* replay_cmd = add_replay_subcommand(app, replay);
  FitArgs fit;
  CLI::App* fit_cmd = add_fit_subcommand(app, fit);
  GraphArgs graph_args;
  CLI::App* graph_cmd = add_graph_subcommand(app, graph_args);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "slamlab: %s\nRun 'slamlab --help' for usage.\n", e.what());
    return 2;
  }

  const std::string command_line = joined_command_line(argc, argv);
  try {
    if (*run_cmd) {
      run.command_line = command_line;
      run.camera_given = camera->count() > 0;
      return run_command(run);
    }
    if (*validate_cmd) return validate_command(validate_path);
    if (*render_cmd) return render_command(render);
    if (*mc_cmd) {
      mc.command_line = command_line;
      return montecarlo_command(mc);
    }
    if (*sweep_cmd) {
      sweep.command_line = command_line;
      return sweep_command(sweep);
    }
    if (*merge_cmd) return merge_command(merge_parts, merge_out);
    if (*fit_cmd) return fit_command(fit);
    if (*graph_cmd) return graph_command(graph_args);
    if (*replay_cmd) {
      replay.command_line = command_line;
      return replay_command(replay);
    }
    if (*bench_cmd) {
      if (bench.visible > bench.landmarks) {
        throw UsageError("bench: --visible must not exceed --landmarks");
      }
      return bench_command(bench);
    }
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "slamlab: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slamlab: %s\n", e.what());
    return 1;
  }
  return 1;
}
