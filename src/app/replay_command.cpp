#include "app/replay_command.hpp"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/outputs.hpp"
#include "metrics/alignment.hpp"
#include "record/run_loop.hpp"
#include "replay/input_error.hpp"
#include "replay/mrclam.hpp"
#include "replay/noise_fit.hpp"
#include "replay/replay.hpp"
#include "replay/slamlab_log.hpp"
#include "results/record_io.hpp"
#include "results/replay_results.hpp"
#include "results/results.hpp"

namespace slamlab {

namespace {

constexpr int kAutomaticFrames = 200;  // as `run`

const std::map<std::string, ProgressMode> kProgressModes{{"auto", ProgressMode::kAuto},
                                                         {"always", ProgressMode::kAlways},
                                                         {"never", ProgressMode::kNever}};

void add_common_options(CLI::App* cmd, ReplayArgs& args) {
  cmd->add_option("--mode", args.mode, "localization (known map) or slam")
      ->check(CLI::IsMember({"localization", "slam"}));
  cmd->add_option("--filters", args.filters,
                  "Estimators, comma separated (default ekf,ukf for localization, ekf for slam)")
      ->delimiter(',');
  cmd->add_flag("--no-dr", args.no_dead_reckoning,
                "Do not add the dead-reckoning track (dr) beside the filters");
  cmd->add_flag("--no-frames", args.no_frames, "Do not draw the PNG frame sequence");
  cmd->add_option("--every", args.every, "Draw a frame every K steps (default: about 200 frames)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--jobs", args.jobs, "Threads for encoding frames")->check(CLI::Range(1, 256));
  cmd->add_option("--out", args.out_dir, "Output folder (default out/<name>)");
  cmd->add_option("--progress", args.progress, "Progress on stderr: auto, always or never")
      ->transform(CLI::CheckedTransformer(kProgressModes, CLI::ignore_case));
  cmd->add_option("--range-std", args.range_std_m, "Sensor range noise std [m]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--bearing-std", args.bearing_std_rad, "Sensor bearing noise std [rad]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--v-std", args.v_std_mps, "Forward velocity noise std per control step [m/s]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--omega-std", args.omega_std_radps,
                  "Angular velocity noise std per control step [rad/s]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--gate", args.gate_probability,
                  "Chi-square innovation gate probability per sighting, 0 for none (mrclam "
                  "default 0.999)")
      ->check(CLI::Range(0.0, 0.999999999));
  cmd->add_option("--gate-reopen", args.gate_reopen_after,
                  "Gate lock-out protection: after N sightings in a row gated out, inflate the "
                  "pose covariance and take the next scan (0: never)")
      ->check(CLI::Range(0, 1000000));
}

Problem problem_of(const std::string& mode, Problem fallback) {
  if (mode == "slam") return Problem::kSlam;
  if (mode == "localization") return Problem::kLocalization;
  return fallback;
}

void apply_overrides(const ReplayArgs& args, ReplayOptions* o) {
  if (!args.filters.empty()) o->filters = args.filters;
  for (const std::string& f : o->filters) {
    bool known = false;
    for (const std::string& n : estimator_names()) known = known || n == f;
    if (!known) throw UsageError("replay: unknown filter '" + f + "'");
  }
  o->dead_reckoning = !args.no_dead_reckoning;
  if (args.range_std_m) o->noise.sensor_cov(0, 0) = *args.range_std_m * *args.range_std_m;
  if (args.bearing_std_rad)
    o->noise.sensor_cov(1, 1) = *args.bearing_std_rad * *args.bearing_std_rad;
  if (args.v_std_mps) o->noise.control_cov(0, 0) = *args.v_std_mps * *args.v_std_mps;
  if (args.omega_std_radps)
    o->noise.control_cov(1, 1) = *args.omega_std_radps * *args.omega_std_radps;
  if (args.gate_probability) o->gate_probability = *args.gate_probability;
  if (args.gate_reopen_after) o->gate_reopen_after = *args.gate_reopen_after;
}

struct Replayed {
  RunRecord record;
  std::vector<ReplayScores> scores;
};

Replayed replay_and_score(const ReplayInput& input, const ReplayOptions& options,
                          const ReplayArgs& args, const std::string& label) {
  const long events = static_cast<long>(input.controls.size() + input.sightings.size());
  RunLoopOptions loop;
  loop.estimators = options.estimators();
  loop.snapshot_every =
      args.every > 0
          ? args.every
          : static_cast<int>(std::max(1L, (events + kAutomaticFrames - 1) / kAutomaticFrames));
  Progress progress(args.progress, label);
  loop.progress = [&](int done, int total) { progress.update(done, total); };
  Replayed r;
  r.record = run_estimators(replay_inputs(input, options), loop);
  progress.finish();
  r.record.command_line = args.command_line;
  for (const FilterTrack& track : r.record.filters)
    r.scores.push_back(score_replay(r.record, track));
  return r;
}

void write_outputs(const Replayed& r, const ReplayArgs& args, const std::string& out_dir) {
  write_replay_results(r.record, r.scores, out_dir);
  write_file_atomically((std::filesystem::path(out_dir) / "run.json").string(),
                        record_to_json(r.record));
  OutputOptions out;
  out.frames = !args.no_frames;
  out.every_steps = r.record.snapshot_every;
  out.jobs = args.jobs;
  out.progress = args.progress;
  std::vector<FilterMetrics> metrics;
  for (const ReplayScores& s : r.scores) metrics.push_back(s.metrics);
  render_outputs(r.record, metrics, out, out_dir);
  for (const ReplayScores& s : r.scores) {
    if (s.metrics.status != TrackStatus::kOk) {
      std::fprintf(stderr, "slamlab: %s diverged at step %d: %s\n", s.metrics.name.c_str(),
                   s.metrics.diverged_step, s.metrics.reason.c_str());
    }
  }
}

std::string fmt(const std::optional<double>& v) {
  if (!v) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", *v);
  return b;
}

void print_fit(const std::string& label, const NoiseFit& f) {
  std::printf(
      "%s: %d sightings (%d range outliers > 1 m); range bias %.4f std %.4f (MAD %.4f) m; "
      "bearing bias %.5f std %.5f (MAD %.5f) rad; %d windows of %.2f s, median step %.4f s: "
      "distance error std %.4f m, "
      "heading error std %.4f rad -> v std %.4f m/s, omega std %.4f rad/s per step\n",
      label.c_str(), f.sightings, f.range_outliers, f.range_bias_m, f.range_std_m,
      f.range_mad_std_m, f.bearing_bias_rad, f.bearing_std_rad, f.bearing_mad_std_rad, f.windows,
      f.window_s, f.median_step_s, f.distance_error_std_m, f.heading_error_std_rad, f.v_std_mps,
      f.omega_std_radps);
}

int replay_mrclam(const ReplayArgs& args) {
  const Problem problem = problem_of(args.mode, Problem::kLocalization);
  std::vector<int> robots;
  if (args.robot == "all") {
    robots = {1, 2, 3, 4, 5};
  } else {
    robots = {std::stoi(args.robot)};
  }
  // Read everything first: a bad file stops the command before anything is written.
  std::vector<ReplayInput> inputs;
  for (int robot : robots) inputs.push_back(read_mrclam(args.path, robot));

  if (args.fit_noise) {
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      print_fit(inputs[i].name, fit_noise(inputs[i]));
      for (double w : {0.5, 2.0, 4.0, 8.0, 16.0}) {
        const NoiseFit f = fit_noise(inputs[i], w);
        std::printf("  window %5.1f s: distance error std %.4f m, heading error std %.4f rad\n", w,
                    f.distance_error_std_m, f.heading_error_std_rad);
      }
    }
    return 0;
  }
  ReplayOptions options = mrclam_replay_options(problem, mrclam_noise_defaults());
  apply_overrides(args, &options);

  std::string base = args.out_dir;
  if (base.empty()) {
    base = (std::filesystem::path("out") /
            (args.robot == "all" ? "mrclam-" + std::filesystem::path(args.path).filename().string()
                                 : inputs.front().name))
               .string();
  }
  OutputFolder folder(base);
  if (robots.size() == 1) {
    const Replayed r = replay_and_score(inputs.front(), options, args, "replaying");
    write_outputs(r, args, folder.staging());
    folder.commit();
    std::printf("%s: %d steps, results in %s\n", r.record.scenario_name.c_str(),
                r.record.step_count(), base.c_str());
    for (const ReplayScores& s : r.scores) {
      std::printf("  %-4s position RMSE %s m, heading RMSE %s rad%s%s\n", s.metrics.name.c_str(),
                  fmt(s.metrics.position_rmse_m).c_str(), fmt(s.metrics.heading_rmse_rad).c_str(),
                  s.landmark_rmse_aligned_m
                      ? (", landmark RMSE aligned " + fmt(s.landmark_rmse_aligned_m) + " m").c_str()
                      : "",
                  s.landmark_rmse_aligned_m
                      ? (" (unaligned " + fmt(s.metrics.landmark_rmse_m) + " m)").c_str()
                      : "");
    }
    return 0;
  }

  // --robot all: each robot in its own folder, and a summary beside them.
  nlohmann::ordered_json summary;
  summary["dataset"] = args.path;
  summary["mode"] = problem == Problem::kSlam ? "slam" : "localization";
  std::string csv =
      "robot,filter,status,position_rmse_m,heading_rmse_rad,landmark_rmse_m,"
      "landmark_rmse_aligned_m,position_rmse_aligned_m,anees,steps\n";
  std::printf("%-6s %-5s %10s %10s %10s %10s\n", "robot", "filter", "pos_rmse", "head_rmse",
              "lm_rmse", "lm_aligned");
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string robot = "robot" + std::to_string(robots[i]);
    const Replayed r = replay_and_score(inputs[i], options, args, "replaying " + robot);
    write_outputs(r, args, (std::filesystem::path(folder.staging()) / robot).string());
    for (const ReplayScores& s : r.scores) {
      const FilterMetrics& m = s.metrics;
      auto opt = [](const std::optional<double>& v) {
        return v ? format_double(*v) : std::string();
      };
      csv += robot + "," + m.name + "," + track_status_name(m.status) + "," +
             format_double(m.position_rmse_m) + "," + format_double(m.heading_rmse_rad) + "," +
             opt(m.landmark_rmse_m) + "," + opt(s.landmark_rmse_aligned_m) + "," +
             opt(s.position_rmse_aligned_m) + "," + opt(m.anees) + "," +
             std::to_string(r.record.step_count()) + "\n";
      auto num = [](const std::optional<double>& v) {
        return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
      };
      summary["robots"][robot][m.name] = {
          {"status", track_status_name(m.status)},
          {"position_rmse_m", m.position_rmse_m},
          {"heading_rmse_rad", m.heading_rmse_rad},
          {"landmark_rmse_m", num(m.landmark_rmse_m)},
          {"landmark_rmse_aligned_m", num(s.landmark_rmse_aligned_m)},
          {"position_rmse_aligned_m", num(s.position_rmse_aligned_m)},
          {"anees", num(m.anees)}};
      std::printf("%-6s %-5s %10s %10s %10s %10s\n", robot.c_str(), m.name.c_str(),
                  fmt(m.position_rmse_m).c_str(), fmt(m.heading_rmse_rad).c_str(),
                  fmt(m.landmark_rmse_m).c_str(), fmt(s.landmark_rmse_aligned_m).c_str());
    }
  }
  write_file_atomically((std::filesystem::path(folder.staging()) / "summary.json").string(),
                        summary.dump(2) + "\n");
  write_file_atomically((std::filesystem::path(folder.staging()) / "summary.csv").string(), csv);
  folder.commit();
  std::printf("results in %s\n", base.c_str());
  return 0;
}

int replay_log(const ReplayArgs& args) {
  const ReplayInput log = read_slamlab_log(args.path);
  if (args.fit_noise) {
    if (log.truth.empty()) throw UsageError("replay log: --fit-noise needs true poses (x lines)");
    print_fit(log.name, fit_noise(log));
    return 0;
  }
  ReplayOptions options = log_replay_options(log);
  options.problem = problem_of(args.mode, options.problem);
  if (args.filters.empty() && !log.problem) {
    options.filters = options.problem == Problem::kSlam ? std::vector<std::string>{"ekf"}
                                                        : std::vector<std::string>{"ekf", "ukf"};
  }
  apply_overrides(args, &options);
  // A log that lists its estimators replays exactly those, as the run it records.
  if (!log.filters.empty() && args.filters.empty()) options.dead_reckoning = false;
  const std::string out_dir =
      args.out_dir.empty() ? (std::filesystem::path("out") / log.name).string() : args.out_dir;
  OutputFolder folder(out_dir);
  const Replayed r = replay_and_score(log, options, args, "replaying");
  // Without true poses (x lines) the errors in the results are against zero poses;
  // metrics.json says "has_truth": false.
  write_outputs(r, args, folder.staging());
  folder.commit();
  std::printf("%s: %d steps, results in %s\n", r.record.scenario_name.c_str(),
              r.record.step_count(), out_dir.c_str());
  return 0;
}

}  // namespace

CLI::App* add_replay_subcommand(CLI::App& app, ReplayArgs& args) {
  auto* replay = app.add_subcommand(
      "replay",
      "Run the estimators on recorded data (MRCLAM dataset or a slamlab log), scored "
      "against its ground truth");
  replay->require_subcommand(1);
  auto* mrclam = replay->add_subcommand(
      "mrclam", "Replay one robot (or all five) of a UTIAS MRCLAM dataset folder");
  mrclam->add_option("dataset", args.path, "Dataset folder (MRCLAM_DatasetN)")->required();
  mrclam->add_option("--robot", args.robot, "Robot 1-5, or all for a summary over the five")
      ->check(CLI::IsMember({"1", "2", "3", "4", "5", "all"}));
  mrclam->add_flag(
      "--fit-noise", args.fit_noise,
      "Print the sensor and odometry noise fitted against the ground truth, then stop");
  add_common_options(mrclam, args);
  mrclam->callback([&args] { args.format = "mrclam"; });

  auto* log = replay->add_subcommand(
      "log", "Replay a slamlab log (written by run --save-log, or recorded on your robot)");
  log->add_option("file", args.path, "Log file")->required();
  log->add_flag("--fit-noise", args.fit_noise,
                "Print the noise fitted against the log's true poses, then stop");
  add_common_options(log, args);
  log->callback([&args] { args.format = "log"; });
  return replay;
}

int replay_command(const ReplayArgs& args) {
  try {
    if (args.format == "mrclam") return replay_mrclam(args);
    if (args.format == "log") return replay_log(args);
    throw UsageError("replay: say mrclam or log");
  } catch (const ReplayInputError& e) {
    std::fprintf(stderr, "slamlab: %s\n", e.what());
    return 2;
  }
}

void save_run_log(const std::string& path, const RunRecord& record, const EstimatorSetup& setup) {
  write_file_atomically(path, slamlab_log_text(log_from_record(record, setup)));
}

}  // namespace slamlab
