#pragma once

// `slamlab replay mrclam DATASET_DIR ...`, `slamlab replay victoria DATASET_DIR ...` and
// `slamlab replay log FILE ...`, and
// the writer behind `slamlab run --save-log FILE`.

#include <optional>
#include <string>
#include <vector>

#include "app/progress.hpp"
#include "core/estimator.hpp"
#include "record/run_record.hpp"

namespace CLI {
class App;
}

namespace slamlab {

struct ReplayArgs {
  std::string format;                // "mrclam", "victoria" or "log"
  std::string path;                  // dataset folder or log file
  std::string robot = "1";           // mrclam: "1".."5", a comma separated list, or "all"
  std::string mode;                  // "localization" or "slam"; empty: log's, else localization
  std::vector<std::string> filters;  // empty: ekf,ukf (localization) or ekf (slam)
  bool no_dead_reckoning = false;    // dr runs beside the filters unless this is set
  bool no_frames = false;
  bool pdf_only = false;  // report.pdf without report.html
  bool no_pdf = false;    // report.html without report.pdf
  int every = 0;          // frame / landmark snapshot interval; 0: automatic
  int jobs = 2;
  std::string out_dir;  // empty: out/<name>
  ProgressMode progress = ProgressMode::kAuto;
  // Overrides of the noise defaults (mrclam) or of the log's own noise model.
  std::optional<double> range_std_m, bearing_std_rad, v_std_mps, omega_std_radps;
  std::optional<double> gate_probability;  // 0: no gate
  std::optional<int> gate_reopen_after;    // rejected sightings in a row before a reopen
  bool fit_noise = false;                  // print the noise fitted to the truth, then stop
  std::string noise_file;                  // mrclam: noise and calibration instead of the defaults
  // victoria: the detections kept, the association without identities, pruning, tentative
  // landmarks and the particle count (unset: victoria_replay_options).
  double min_range_m = 5.0;
  double max_range_m = 70.0;
  std::string association = "jcbb";
  std::optional<int> prune_misses, confirm_sightings, particles;
  std::optional<double> prune_range_m;
  std::vector<std::string> exports;  // --export: "tum", "g2o" (app/export_files.hpp)
  std::string command_line;
};

// `slamlab fit mrclam DATASET_DIR --robot LIST --out FILE [--evaluate LIST] [--use FILE]`.
struct FitArgs {
  std::string path;
  std::string robots = "all";  // "all" or a comma separated list of 1..5
  std::string out;             // the noise file to write; empty: print only
  std::string evaluate;        // robots to replay with the fitted (or --use) noise
  std::string use;             // skip the fit: "defaults" or a noise file, for --evaluate
  bool consider = false;       // the persistent sensor error as consider parameters (ekf, ukf)
};

// Adds the `replay` subcommand (with `mrclam` and `log` under it) to app, filling args.
// Returns the `replay` subcommand, so the caller can test `if (*cmd)` after parsing.
CLI::App* add_replay_subcommand(CLI::App& app, ReplayArgs& args);

// Adds the `fit` subcommand; returns it.
CLI::App* add_fit_subcommand(CLI::App& app, FitArgs& args);
// Fits the noise model of MRCLAM robots and writes it (src/replay/README.md, "Noise model");
// bad input returns 2 before anything is written.
int fit_command(const FitArgs& args);

// Runs a replay. Bad input (a missing or malformed file, an option out of range) prints
// one message naming the file and line and returns 2, before anything is written.
int replay_command(const ReplayArgs& args);

// `run --save-log FILE`: writes the run's commands, scans, true poses, map and estimator
// setup as a slamlab log (src/replay/README.md); `replay log FILE` reproduces the run's
// estimates bit for bit. Throws std::runtime_error when the file cannot be written.
void save_run_log(const std::string& path, const RunRecord& record, const EstimatorSetup& setup);

}  // namespace slamlab
