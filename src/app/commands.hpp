#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/progress.hpp"

namespace slamlab {

// Bad command-line input: exit status 2, like a bad scenario.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunArgs {
  std::string scenario_path;
  std::string out_dir;               // empty: out/<scenario name>
  std::vector<std::string> filters;  // empty: the scenario's
  std::optional<std::uint64_t> seed;
  bool no_frames = false;
  bool pdf_only = false;  // report.pdf without report.html
  bool no_pdf = false;    // report.html without report.pdf
  int every = 0;          // 0: the scenario's render.every, or automatic
  int jobs = 2;
  ProgressMode progress = ProgressMode::kAuto;
  std::string command_line;
  std::string save_log;  // also write the run as a slamlab log (replay with `replay log`)
  bool view3d = false;   // or the scenario's render.view3d
  std::string camera = "fixed";
  bool camera_given = false;         // --camera on the command line: refused without the 3-D view
  std::vector<std::string> exports;  // --export: "tum", "g2o" (app/export_files.hpp)
};

struct MonteCarloArgs {
  std::string scenario_path;
  std::string out_dir;
  int runs = 0;
  int jobs = 1;
  std::vector<std::string> filters;
  std::optional<std::uint64_t> seed;
  ProgressMode progress = ProgressMode::kAuto;
  std::string command_line;  // without --shard, so that merged shards record one process's
  std::string shard;         // "K/N": only that part of the seeds, written as a part file
};

struct SweepArgs {
  std::string scenario_path;
  std::vector<std::string> vary;  // KEY=VALUES, one or two
  std::string out_dir;            // empty: out/<scenario name>-sweep
  int runs = 0;
  int jobs = 1;
  std::vector<std::string> filters;
  std::optional<std::uint64_t> seed;
  ProgressMode progress = ProgressMode::kAuto;
  std::string command_line;  // without --shard
  std::string shard;         // "K/N"
};

struct RenderArgs {
  std::string out_dir;  // a finished run's folder, holding run.json
  bool no_frames = false;
  int every = 0;  // 0: the interval the run was recorded with
  int jobs = 2;
  ProgressMode progress = ProgressMode::kAuto;
};

struct BenchArgs {
  std::string filter = "ekf";
  int landmarks = 100;
  int visible = 10;
  int steps = 0;       // 0: chosen from the map size
  bool dense = false;  // turn the compressed filter off (for comparison)
};

int run_command(const RunArgs& args);
int validate_command(const std::string& scenario_path);
int render_command(const RenderArgs& args);
int montecarlo_command(const MonteCarloArgs& args);
int sweep_command(const SweepArgs& args);
// Merges the part files of `montecarlo --shard` or `sweep --shard` into the files one
// process writes (montecarlo_output.cpp).
int merge_command(const std::vector<std::string>& parts, const std::string& out_dir);
int bench_command(const BenchArgs& args);

}  // namespace slamlab
