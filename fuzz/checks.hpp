#pragma once

// What every fuzz target checks of one input, shared by the libFuzzer entry points and by
// the regression test that replays the saved crash inputs through the same code. A reader
// may accept an input or refuse it with its documented error (whose message must start with
// the file's name); anything else escapes as an exception (an undocumented error type, or a
// FuzzFinding when an oracle below fails), and a crash is a crash.

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace slamlab::fuzz {

// An input that broke a property the readers promise (a round trip that changes the data,
// a refusal that does not name the file, a non-finite or non-increasing step time).
class FuzzFinding : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// A fresh folder under the system's temporary folder for the readers that read files; removed
// with everything in it when this goes.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct Outcome {
  bool accepted = false;
  std::string refusal;  // the reader's message when it refused the input
};

// The scenario loader: parse_scenario on the text, labelled "fuzz.json".
Outcome check_scenario(std::string_view text);

// The run record reader: record_from_json; an accepted record must write (record_to_json)
// and read back to the same text.
Outcome check_run_record(std::string_view text);

// The slamlab log reader, then the event grid (replay_inputs with log_replay_options), as
// `replay log` runs them. An accepted log must write (slamlab_log_text) and read back to the
// same text, and every step of its run-loop inputs must have a finite time after the one
// before. scratch_dir: an existing folder the input is written into (the reader reads files).
Outcome check_slamlab_log(std::string_view text, const std::string& scratch_dir);

// One input holding a whole MRCLAM dataset folder, the files in kMrclamBundleFiles order,
// each ended by a form feed ('\f'); a file left out (the input ends first) is missing.
inline constexpr const char* kMrclamBundleFiles[] = {
    "Barcodes.dat", "Landmark_Groundtruth.dat", "Robot1_Odometry.dat", "Robot1_Measurement.dat",
    "Robot1_Groundtruth.dat"};
inline constexpr char kMrclamBundleSeparator = '\f';
std::vector<std::pair<std::string, std::string>> split_mrclam_bundle(std::string_view bundle);

// The MRCLAM reader (robot 1) on the folder the bundle describes, written into scratch_dir
// (emptied first), then the event grid (replay_inputs with the MRCLAM defaults), as
// `replay mrclam` runs them; the same step-time oracle as the log.
Outcome check_mrclam(std::string_view bundle, const std::string& scratch_dir);

}  // namespace slamlab::fuzz
