#include "app/replay_command.hpp"

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/commands.hpp"
#include "app/export_files.hpp"
#include "app/noise_file.hpp"
#include "app/outputs.hpp"
#include "core/estimator_registry.hpp"
#include "metrics/alignment.hpp"
#include "metrics/chi_square.hpp"
#include "record/run_loop.hpp"
#include "replay/input_error.hpp"
#include "replay/mrclam.hpp"
#include "replay/noise_fit.hpp"
#include "replay/replay.hpp"
#include "replay/slamlab_log.hpp"
#include "replay/victoria.hpp"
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
  auto* pdf_only =
      cmd->add_flag("--pdf-only", args.pdf_only, "Write report.pdf but not report.html");
  cmd->add_flag("--no-pdf", args.no_pdf, "Write report.html but not report.pdf")
      ->excludes(pdf_only);
  cmd->add_option("--every", args.every, "Draw a frame every K steps (default: about 200 frames)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--export", args.exports,
                  "Also write OUT/export/<filter>.tum (TUM trajectories) and/or OUT/export/run.g2o "
                  "(the run's odometry and sightings): tum,g2o")
      ->delimiter(',')
      ->check(CLI::IsMember(export_formats()));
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
  EstimatorSetup setup;  // the common setup the estimators were made from (for --export g2o)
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
  RunInputs run_inputs = replay_inputs(input, options);
  r.setup = run_inputs.setup;
  r.record = run_estimators(std::move(run_inputs), loop);
  progress.finish();
  r.record.command_line = args.command_line;
  for (const FilterTrack& track : r.record.filters)
    r.scores.push_back(score_replay(r.record, track));
  return r;
}

void write_outputs(const Replayed& r, const ReplayArgs& args, const std::string& out_dir) {
  write_replay_results(r.record, r.scores, out_dir);
  write_file_atomically_with((std::filesystem::path(out_dir) / "run.json").string(),
                             [&](std::ostream& out) { write_record_json(out, r.record); });
  OutputOptions out;
  out.frames = !args.no_frames;
  out.html = !args.pdf_only;
  out.pdf = !args.no_pdf;
  out.every_steps = r.record.snapshot_every;
  out.jobs = args.jobs;
  out.progress = args.progress;
  std::vector<FilterMetrics> metrics;
  for (const ReplayScores& s : r.scores) metrics.push_back(s.metrics);
  render_outputs(r.record, metrics, out, out_dir);
  write_exports(r.record, r.setup, args.exports, out_dir);
  for (const ReplayScores& s : r.scores) {
    if (s.metrics.status != TrackStatus::kOk) {
      std::fprintf(stderr, "slamlab: %s diverged at step %d: %s\n", s.metrics.name.c_str(),
                   s.metrics.diverged_step, s.metrics.reason.c_str());
    }
  }
}

// Of the steps with a defined pose NEES, the share at or below the 95 % chi-square(3) bound.
std::optional<double> share_below_bound(const std::vector<double>& nees) {
  const double bound = chi_square_quantile(0.95, 3);
  int defined = 0, below = 0;
  for (double x : nees) {
    if (std::isnan(x)) continue;
    ++defined;
    if (x <= bound) ++below;
  }
  if (defined == 0) return std::nullopt;
  return static_cast<double>(below) / defined;
}

std::string fmt(const std::optional<double>& v) {
  if (!v) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", *v);
  return b;
}

void print_fit(const std::string& label, const NoiseFit& f) {
  std::printf("%s: %d sightings (outliers: %d range, %d bearing)\n", label.c_str(), f.sightings,
              f.range_outliers, f.bearing_outliers);
  std::printf("  command delay %.2f s, v scale %.4f (se %.4f), omega scale %.4f (se %.4f)\n",
              f.command_delay_s.value, f.v_scale.value, f.v_scale.se, f.omega_scale.value,
              f.omega_scale.se);
  std::printf(
      "  sighting delay %.2f s; range = %.4f (se %.4f) m + r (%.4f (se %.4f) %+.4f (se %.4f) "
      "b^2); bearing bias %.5f (se %.5f) rad\n",
      f.sighting_delay_s.value, f.range_bias_m.value, f.range_bias_m.se, f.range_scale.value,
      f.range_scale.se, f.range_off_axis_per_rad2.value, f.range_off_axis_per_rad2.se,
      f.bearing_bias_rad.value, f.bearing_bias_rad.se);
  std::printf(
      "  residual std (1.4826 MAD): range %.4f m (uncalibrated %.4f), bearing %.5f rad "
      "(uncalibrated %.5f)\n",
      f.range_std_m.value, f.raw_range_std_m, f.bearing_std_rad.value, f.raw_bearing_std_rad);
  std::printf(
      "  successive sightings of a landmark (%d pairs): correlation range %.3f, bearing %.3f "
      "-> std x %.2f, x %.2f\n",
      f.correlation_pairs, f.range_lag1_correlation, f.bearing_lag1_correlation,
      f.range_std_inflation(), f.bearing_std_inflation());
  for (const NoiseFit::LagCorrelation& c : f.lag_correlation) {
    std::printf(
        "  lag (%5.2f, %5.2f] s, mean %5.2f s (%6d pairs): correlation range %.3f, "
        "bearing %.3f\n",
        c.lo_s, c.hi_s, c.mean_lag_s, c.pairs, c.range, c.bearing);
  }
  std::printf(
      "  -> bias correlation time %.2f s; different landmarks within 0.05 s (%d pairs): "
      "correlation range %.3f, bearing %.3f\n",
      f.bias_correlation_time_s, f.cross_landmark_pairs, f.cross_landmark_range_correlation,
      f.cross_landmark_bearing_correlation);
  for (const OdometryWindow& w : f.odometry) {
    std::printf(
        "  odometry over %5.2f s (%5d windows): distance error std %.4f m, heading %.4f rad; "
        "variance per s %.3g m^2, %.3g rad^2\n",
        w.window_s, w.windows, w.distance_error_std_m, w.heading_error_std_rad,
        w.distance_error_std_m * w.distance_error_std_m / w.window_s,
        w.heading_error_std_rad * w.heading_error_std_rad / w.window_s);
  }
  std::printf(
      "  per step (median %.4f s, from the %.2f s windows): v std %.4f m/s, omega std %.4f rad/s\n",
      f.median_step_s, f.window_s, f.v_std_mps, f.omega_std_radps);
}

std::vector<int> robot_list(const std::string& text, const std::string& option) {
  if (text == "all") return {1, 2, 3, 4, 5};
  std::vector<int> robots;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.size() != 1 || item[0] < '1' || item[0] > '5')
      throw UsageError(option + ": expected all or a comma separated list of 1..5, found '" + text +
                       "'");
    const int r = item[0] - '0';
    if (std::find(robots.begin(), robots.end(), r) == robots.end()) robots.push_back(r);
  }
  if (robots.empty()) throw UsageError(option + ": no robot given");
  return robots;
}

int replay_mrclam(const ReplayArgs& args) {
  const Problem problem = problem_of(args.mode, Problem::kLocalization);
  const std::vector<int> robots = robot_list(args.robot, "--robot");
  // Read everything first: a bad file stops the command before anything is written.
  std::vector<ReplayInput> inputs;
  for (int robot : robots) inputs.push_back(read_mrclam(args.path, robot));
  const MrclamNoiseDefaults noise =
      args.noise_file.empty() ? mrclam_noise_defaults() : read_noise_file(args.noise_file);

  if (args.fit_noise) {
    for (const ReplayInput& in : inputs) print_fit(in.name, fit_noise({in}));
    if (inputs.size() > 1) print_fit("pooled", fit_noise(inputs));
    return 0;
  }
  ReplayOptions options = mrclam_replay_options(problem, noise);
  apply_overrides(args, &options);

  std::string base = args.out_dir;
  if (base.empty()) {
    base = (std::filesystem::path("out") /
            (robots.size() > 1 ? "mrclam-" + std::filesystem::path(args.path).filename().string()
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
  summary["mode"] = problem_name(problem);
  std::string csv =
      "robot,filter,status,position_rmse_m,heading_rmse_rad,landmark_rmse_m,"
      "landmark_rmse_aligned_m,position_rmse_aligned_m,anees,steps\n";
  std::printf("%-6s %-5s %10s %10s %10s %10s %8s %8s\n", "robot", "filter", "pos_rmse", "head_rmse",
              "lm_rmse", "lm_aligned", "anees", "nees<95%");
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
      std::printf("%-6s %-5s %10s %10s %10s %10s %8s %8s\n", robot.c_str(), m.name.c_str(),
                  fmt(m.position_rmse_m).c_str(), fmt(m.heading_rmse_rad).c_str(),
                  fmt(m.landmark_rmse_m).c_str(), fmt(s.landmark_rmse_aligned_m).c_str(),
                  fmt(m.anees).c_str(), fmt(share_below_bound(m.nees)).c_str());
    }
  }
  write_file_atomically((std::filesystem::path(folder.staging()) / "summary.json").string(),
                        summary.dump(2) + "\n");
  write_file_atomically((std::filesystem::path(folder.staging()) / "summary.csv").string(), csv);
  folder.commit();
  std::printf("results in %s\n", base.c_str());
  return 0;
}

int replay_victoria(const ReplayArgs& args) {
  if (!(args.min_range_m >= 0.0 && args.max_range_m > args.min_range_m)) {
    throw UsageError("replay victoria: --min-range must be >= 0 and below --max-range");
  }
  VictoriaReadOptions read;
  read.min_range_m = args.min_range_m;
  read.max_range_m = args.max_range_m;
  const ReplayInput input = read_victoria(args.path, read);
  ReplayOptions options = victoria_replay_options(read);
  if (!args.mode.empty() && args.mode != "slam") {
    throw UsageError("replay victoria: only --mode slam (there is no known map)");
  }
  options.association.method =
      args.association == "nearest" ? AssociationMethod::kNearest : AssociationMethod::kJcbb;
  if (args.prune_misses) options.association.prune_misses = *args.prune_misses;
  if (args.prune_range_m) options.association.sensor_range_m = *args.prune_range_m;
  if (args.confirm_sightings) options.provisional.confirm_sightings = *args.confirm_sightings;
  if (args.particles) options.particles.count = *args.particles;
  apply_overrides(args, &options);
  const std::string out_dir =
      args.out_dir.empty() ? (std::filesystem::path("out") / input.name).string() : args.out_dir;
  OutputFolder folder(out_dir);
  Replayed r = replay_and_score(input, options, args, "replaying");
  // GPS is in its own frame: the pictures show the fixes moved onto the first estimator's
  // map by the inverse of that estimator's alignment (the scores align each one its own way).
  for (const ReplayScores& s : r.scores) {
    if (s.metrics.name == "dr" || !s.reference || !s.reference->alignment) continue;
    const RigidTransform2& a = *s.reference->alignment;
    const Eigen::Rotation2Dd back(-a.rotation_rad);
    for (const PositionFix& f : r.record.reference_fixes)
      r.record.reference_fixes_drawn.push_back({f.t_s, back * (f.position_m - a.translation_m)});
    r.record.reference_label = "GPS fixes (aligned to " + s.metrics.name + ")";
    break;
  }
  write_outputs(r, args, folder.staging());
  folder.commit();
  std::printf("%s: %d steps, %zu GPS fixes, results in %s\n", r.record.scenario_name.c_str(),
              r.record.step_count(), r.record.reference_fixes.size(), out_dir.c_str());
  std::printf("  %-10s %12s %8s %7s %9s %12s\n", "estimator", "gps_rmse_m", "fixes", "mapped",
              "spurious", "us_per_step");
  for (const ReplayScores& s : r.scores) {
    const ReferenceScores g = s.reference.value_or(ReferenceScores{});
    std::printf("  %-10s %12s %8d %7d %9d %12.1f%s\n", s.metrics.name.c_str(),
                fmt(g.reference_rmse_m).c_str(), g.fixes_scored, g.landmarks_mapped,
                g.landmarks_spurious, s.metrics.runtime_us_per_step,
                s.metrics.status == TrackStatus::kOk ? "" : " diverged");
  }
  return 0;
}

int replay_log(const ReplayArgs& args) {
  const ReplayInput log = read_slamlab_log(args.path);
  if (args.fit_noise) {
    if (log.truth.empty()) throw UsageError("replay log: --fit-noise needs true poses (x lines)");
    print_fit(log.name, fit_noise({log}));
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

// Replays each robot with the noise given: EKF, UKF and PF localization and EKF-SLAM, one
// row per filter, no files written.
void evaluate(const std::vector<ReplayInput>& inputs, const std::vector<int>& robots,
              const MrclamNoiseDefaults& noise) {
  // anis: mean NIS per update step (each step's dof is 2 x its sightings; anis_exp the mean
  // dof, what a consistent filter gives); nis_in: share of update steps in their 95 % band.
  std::printf("%-6s %-9s %9s %7s %9s %7s %8s %7s %11s\n", "robot", "filter", "pos_rmse", "anees",
              "nees<95%", "anis", "anis_exp", "nis_in", "map_aligned");
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    for (Problem problem : {Problem::kLocalization, Problem::kSlam}) {
      ReplayOptions o = mrclam_replay_options(problem, noise);
      o.filters = problem == Problem::kSlam ? std::vector<std::string>{"ekf"}
                                            : std::vector<std::string>{"ekf", "ukf", "pf"};
      o.dead_reckoning = false;
      RunLoopOptions loop;
      loop.estimators = o.estimators();
      const RunRecord r = run_estimators(replay_inputs(inputs[i], o), loop);
      for (const FilterTrack& t : r.filters) {
        const ReplayScores s = score_replay(r, t);
        const std::string name = t.name + (problem == Problem::kSlam ? "-slam" : "");
        std::printf("%-6d %-9s %9s %7s %9s %7s %8s %7s %11s%s\n", robots[i], name.c_str(),
                    fmt(s.metrics.position_rmse_m).c_str(), fmt(s.metrics.anees).c_str(),
                    fmt(share_below_bound(s.metrics.nees)).c_str(),
                    fmt(s.metrics.nis.anis()).c_str(), fmt(s.metrics.nis.anis_expected()).c_str(),
                    fmt(s.metrics.nis.in_95_band()).c_str(), fmt(s.landmark_rmse_aligned_m).c_str(),
                    s.metrics.status == TrackStatus::kOk ? "" : " diverged");
      }
    }
  }
}

int fit_mrclam(const FitArgs& args) {
  const std::vector<int> fit_robots = robot_list(args.robots, "--robot");
  const std::vector<int> eval_robots =
      args.evaluate.empty() ? std::vector<int>{} : robot_list(args.evaluate, "--evaluate");
  std::vector<ReplayInput> fit_inputs, eval_inputs;
  if (args.use.empty())
    for (int r : fit_robots) fit_inputs.push_back(read_mrclam(args.path, r));
  for (int r : eval_robots) eval_inputs.push_back(read_mrclam(args.path, r));
  MrclamNoiseDefaults noise;
  if (args.use == "defaults") {
    noise = mrclam_noise_defaults();
  } else if (!args.use.empty()) {
    noise = read_noise_file(args.use);
  } else {
    const NoiseFit f = fit_noise(fit_inputs);
    print_fit("robots " + args.robots, f);
    noise = noise_from_fit(f, mrclam_noise_defaults(), args.consider);
    if (!args.out.empty()) {
      std::string robots;
      for (int r : fit_robots) robots += (robots.empty() ? "" : ",") + std::to_string(r);
      write_file_atomically(args.out,
                            noise_file_text(noise, "MRCLAM " + args.path + " robots " + robots));
      std::printf("noise file: %s\n", args.out.c_str());
    }
  }
  if (!eval_inputs.empty()) evaluate(eval_inputs, eval_robots, noise);
  return 0;
}

}  // namespace

CLI::App* add_fit_subcommand(CLI::App& app, FitArgs& args) {
  auto* fit = app.add_subcommand(
      "fit", "Fit the noise model (calibration and noise) of recorded data to its ground truth");
  fit->require_subcommand(1);
  auto* mrclam = fit->add_subcommand("mrclam", "Fit to robots of a UTIAS MRCLAM dataset folder");
  mrclam->add_option("dataset", args.path, "Dataset folder (MRCLAM_DatasetN)")->required();
  mrclam->add_option("--robot", args.robots, "Robots to fit to: all, or a comma separated list");
  mrclam->add_option("--out", args.out, "Noise file to write (read by 'replay mrclam --noise')");
  mrclam->add_option("--evaluate", args.evaluate,
                     "Then replay these robots (all, or a list) with the noise and print RMSE, "
                     "ANEES, the share of steps below the 95% NEES bound, ANIS with its "
                     "expected value and the share of update steps in their NIS band");
  mrclam->add_option("--use", args.use,
                     "Do not fit: evaluate with 'defaults' (the shipped noise) or a noise file");
  mrclam->add_flag("--consider", args.consider,
                   "EKF and UKF localization: white sensor noise plus per-landmark range and "
                   "bearing biases as Schmidt consider parameters, instead of the inflated std");
  return fit;
}

int fit_command(const FitArgs& args) {
  try {
    if (!args.use.empty() && !args.out.empty())
      throw UsageError("fit: --use evaluates a given noise; it writes nothing (drop --out)");
    return fit_mrclam(args);
  } catch (const ReplayInputError& e) {
    std::fprintf(stderr, "slamlab: %s\n", e.what());
    return 2;
  }
}

CLI::App* add_replay_subcommand(CLI::App& app, ReplayArgs& args) {
  auto* replay = app.add_subcommand(
      "replay",
      "Run the estimators on recorded data (MRCLAM, Victoria Park or a slamlab log), scored "
      "against its ground truth");
  replay->require_subcommand(1);
  auto* mrclam = replay->add_subcommand(
      "mrclam", "Replay one robot (or all five) of a UTIAS MRCLAM dataset folder");
  mrclam->add_option("dataset", args.path, "Dataset folder (MRCLAM_DatasetN)")->required();
  mrclam->add_option("--robot", args.robot,
                     "Robot 1-5, a comma separated list, or all, with a summary over them");
  mrclam->add_option("--noise", args.noise_file,
                     "Noise file (written by 'slamlab fit') instead of the shipped defaults");
  mrclam->add_flag(
      "--fit-noise", args.fit_noise,
      "Print the noise model fitted against the ground truth (each robot, and pooled), then "
      "stop; 'slamlab fit' writes it as a noise file");
  add_common_options(mrclam, args);
  mrclam->callback([&args] { args.format = "mrclam"; });

  auto* victoria = replay->add_subcommand(
      "victoria",
      "SLAM on the raw Victoria Park files (a car, trees without identities), scored against "
      "GPS after the best rigid alignment");
  victoria->add_option("dataset", args.path, "Dataset folder (DRS.txt, measurements.dat, ...)")
      ->required();
  victoria->add_option("--min-range", args.min_range_m, "Detections nearer than this dropped [m]")
      ->check(CLI::NonNegativeNumber);
  victoria->add_option("--max-range", args.max_range_m, "Detections farther than this dropped [m]")
      ->check(CLI::PositiveNumber);
  victoria->add_option("--association", args.association, "nearest or jcbb (default jcbb)")
      ->check(CLI::IsMember({"nearest", "jcbb"}));
  victoria
      ->add_option("--prune-misses", args.prune_misses,
                   "Remove a landmark missed in view this many times more than seen "
                   "(0: never; default 10)")
      ->check(CLI::Range(0, 1000000));
  victoria
      ->add_option("--prune-range", args.prune_range_m,
                   "Count a miss only for a landmark predicted within this range [m] (default " +
                       format_double(kVictoriaPruneRangeM) + ")")
      ->check(CLI::PositiveNumber);
  victoria
      ->add_option("--confirm", args.confirm_sightings,
                   "Sightings that confirm a tentative landmark (1: no tentative list; "
                   "default 2)")
      ->check(CLI::Range(1, 1000));
  victoria->add_option("--particles", args.particles, "Particles of fastslam1/2 (default 50)")
      ->check(CLI::Range(1, 100000));
  add_common_options(victoria, args);
  victoria->callback([&args] { args.format = "victoria"; });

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
    if (args.format == "victoria") return replay_victoria(args);
    throw UsageError("replay: say mrclam, victoria or log");
  } catch (const ReplayInputError& e) {
    std::fprintf(stderr, "slamlab: %s\n", e.what());
    return 2;
  }
}

void save_run_log(const std::string& path, const RunRecord& record, const EstimatorSetup& setup) {
  write_file_atomically(path, slamlab_log_text(log_from_record(record, setup)));
}

}  // namespace slamlab
