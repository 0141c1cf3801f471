#include "fuzz/checks.hpp"

#include <stdlib.h>  // mkdtemp

#include <cmath>
#include <filesystem>
#include <fstream>

#include "record/run_loop.hpp"
#include "replay/input_error.hpp"
#include "replay/mrclam.hpp"
#include "replay/replay.hpp"
#include "replay/slamlab_log.hpp"
#include "results/record_io.hpp"
#include "scenario/scenario.hpp"

namespace slamlab::fuzz {

namespace {

namespace fs = std::filesystem;

void write_file(const fs::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write " + path.string());
}

// A reader's message is printed as it is: it must say which file it is about.
Outcome refused(const std::string& message, const std::string& file_label) {
  if (message.compare(0, file_label.size(), file_label) != 0) {
    throw FuzzFinding("refusal does not start with the file name '" + file_label + "': " + message);
  }
  return Outcome{false, message};
}

// What the estimators are given: every step later than the one before by a finite time.
void check_step_times(const RunInputs& inputs) {
  const std::vector<double>& t = inputs.record.t_s;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k])) throw FuzzFinding("step " + std::to_string(k) + ": time not finite");
    if (k == 0) continue;
    const double dt = t[k] - t[k - 1];
    if (!(dt > 0.0) || !std::isfinite(dt)) {
      throw FuzzFinding("step " + std::to_string(k) + ": time step " + std::to_string(dt) +
                        " s is not finite and positive");
    }
  }
}

}  // namespace

ScratchDir::ScratchDir() {
  std::string pattern = (fs::temp_directory_path() / "slamlab-fuzz-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("fuzz: cannot make a folder in /tmp");
  path_ = pattern;
}

ScratchDir::~ScratchDir() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

Outcome check_scenario(std::string_view text) {
  const std::string label = "fuzz.json";
  try {
    parse_scenario(std::string(text), label);
  } catch (const ScenarioError& e) {
    return refused(e.what(), label);
  }
  return Outcome{true, {}};
}

Outcome check_run_record(std::string_view text) {
  const std::string label = "run.json";
  RunRecord record;
  try {
    record = record_from_json(std::string(text), label);
  } catch (const std::invalid_argument& e) {
    return refused(e.what(), label);
  }
  const std::string written = record_to_json(record);
  const std::string rewritten = record_to_json(record_from_json(written, "written run.json"));
  if (rewritten != written) throw FuzzFinding("run.json changes when written and read back");
  return Outcome{true, {}};
}

Outcome check_slamlab_log(std::string_view text, const std::string& scratch_dir) {
  const std::string path = (fs::path(scratch_dir) / "fuzz.log").string();
  write_file(path, text);
  try {
    const ReplayInput log = read_slamlab_log(path);
    const std::string written = slamlab_log_text(log);
    write_file(path, written);
    if (slamlab_log_text(read_slamlab_log(path)) != written) {
      throw FuzzFinding("the log changes when written and read back");
    }
    check_step_times(replay_inputs(log, log_replay_options(log)));
  } catch (const ReplayInputError& e) {
    return refused(e.what(), path);
  }
  return Outcome{true, {}};
}

std::vector<std::pair<std::string, std::string>> split_mrclam_bundle(std::string_view bundle) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const char* name : kMrclamBundleFiles) {
    if (bundle.empty()) break;
    const std::size_t end = bundle.find(kMrclamBundleSeparator);
    files.emplace_back(name, std::string(bundle.substr(0, end)));
    bundle = end == std::string_view::npos ? std::string_view() : bundle.substr(end + 1);
  }
  return files;
}

Outcome check_mrclam(std::string_view bundle, const std::string& scratch_dir) {
  const fs::path dir = fs::path(scratch_dir) / "mrclam";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& [name, text] : split_mrclam_bundle(bundle)) write_file(dir / name, text);
  try {
    const ReplayInput input = read_mrclam(dir.string(), 1);
    check_step_times(replay_inputs(
        input, mrclam_replay_options(Problem::kLocalization, mrclam_noise_defaults())));
  } catch (const ReplayInputError& e) {
    return refused(e.what(), dir.string());
  }
  return Outcome{true, {}};
}

}  // namespace slamlab::fuzz
