#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/progress.hpp"
#include "metrics/metrics.hpp"
#include "record/run_record.hpp"

namespace slamlab {

struct OutputOptions {
  bool frames = true;
  bool html = true;     // report.html
  bool pdf = true;      // report.pdf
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

// The output folder of one command, written whole. Everything is written into a staging
// folder beside it (`.NAME.staging-PID` in the same parent), which takes the folder's place
// in one rename when commit() is called: until then the folder keeps the previous results,
// and it never holds files of two runs. A command that fails leaves the previous folder as
// it was and removes its staging folder; one killed leaves only its staging folder, which
// the next command on the same folder removes.
// An output folder that cannot be written (a file in its place, no permission): not bad
// input but something that stops the work, exit status 1 (spec/cli.md). An invalid_argument,
// so the Python module raises ValueError for it as for bad arguments.
class OutputFolderError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class OutputFolder {
 public:
  // Creates the parent and the staging folder: an OutputFolderError naming out_dir when it
  // cannot be written (or is a file), so a command checks this before any work; a
  // UsageError when out_dir names no folder at all ("/", "").
  explicit OutputFolder(const std::string& out_dir);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::string& staging() const { return staging_; }
  // Carries the files of the current folder for which `wanted` (given the path relative to
  // the folder) is true into the staging folder (hard links, else copies; the writers
  // replace files by renaming, so the previous folder is never changed through a link):
  // `render OUT` keeps the results (top-level *.json and *.csv: keep_results) and draws anew
  // beside them; `montecarlo` keeps whatever a run wrote into the same folder.
  void keep(const std::function<bool(const std::filesystem::path& relative)>& wanted) const;
  void keep_results() const;
  // The staging folder becomes out_dir (exchanged with the previous one, which is removed).
  void commit();

 private:
  std::string out_dir_;
  std::string staging_;
  bool committed_ = false;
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
// Whether a file named on the command line (--save-log) can be written, checked before
// any work by creating and removing its temporary: an OutputFolderError naming option and
// path when it cannot (a folder in its place, a file in its folder's, no permission).
void check_output_file(const std::string& path, const std::string& option);

void check_frame_count(std::uint64_t steps, int requested, const std::string& key);

}  // namespace slamlab
