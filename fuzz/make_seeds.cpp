// Writes the fuzz targets' seed corpora from the tree, so that no seed is copied by hand:
//   make_seeds SOURCE_DIR OUT_DIR
// OUT_DIR/scenario: the shipped scenarios as they are; OUT_DIR/run_record and
// OUT_DIR/slamlab_log: the run.json and the saved log of a short run (six steps, four
// particles, one landmark snapshot) of each shipped scenario with every estimator of its problem;
// OUT_DIR/mrclam: the MRCLAM cut of tests/data as one bundle (fuzz/checks.hpp), its timed files cut
// to their first seconds.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/estimator_registry.hpp"
#include "fuzz/checks.hpp"
#include "replay/slamlab_log.hpp"
#include "results/record_io.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace {

namespace fs = std::filesystem;
using namespace slamlab;

constexpr int kSeedRunSteps = 6;
constexpr int kSeedParticles = 4;
constexpr double kMrclamSeedSpanS = 1.0;  // of data after the first command and Vicon sample

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("make_seeds: cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("make_seeds: cannot write " + path.string());
}

void write_scenario_seeds(const fs::path& source, const fs::path& out) {
  for (const auto& entry : fs::directory_iterator(source / "scenarios")) {
    if (entry.path().extension() != ".json") continue;
    fs::create_directories(out / "scenario");
    fs::create_directories(out / "run_record");
    fs::create_directories(out / "slamlab_log");
    const std::string stem = entry.path().stem().string();
    write_file(out / "scenario" / (stem + ".json"), read_file(entry.path()));

    Scenario s = load_scenario(entry.path().string());
    s.sim.duration_s = kSeedRunSteps * s.sim.dt_s;
    // A few particles: the run.json of hundreds is a megabyte, which slows the fuzzer a
    // hundredfold and adds nothing a few do not show.
    s.sim.estimators.particles.count = kSeedParticles;
    FilterRunOptions options;
    options.problem = s.problem;
    options.filters = estimator_names_for(s.problem);
    options.unscented = s.unscented;
    options.snapshot_every = kSeedRunSteps;
    RunRecord record = run_filters(s.sim, simulate(s.sim), options);
    record.scenario_name = s.name;
    record.description = s.description;
    record.command_line = "slamlab run " + entry.path().filename().string();
    write_file(out / "run_record" / (stem + ".json"), record_to_json(record));
    write_file(
        out / "slamlab_log" / (stem + ".log"),
        slamlab_log_text(log_from_record(record, estimator_setup(s.sim, s.problem, s.unscented))));
  }
}

// The lines of a timed MRCLAM file up to `end_s` (Unix s); header lines kept.
std::string cut_timed_file(const std::string& text, double end_s) {
  std::istringstream in(text);
  std::string line;
  std::string kept;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    double t = 0.0;
    if (line.find('#') == std::string::npos && fields >> t && t > end_s) break;
    kept += line + "\n";
  }
  return kept;
}

double first_time(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    double t = 0.0;
    if (line.find('#') == std::string::npos && fields >> t) return t;
  }
  return 0.0;
}

void write_mrclam_seed(const fs::path& source, const fs::path& out) {
  const fs::path cut = source / "tests" / "data" / "mrclam_cut";
  const std::string odometry = read_file(cut / "Robot3_Odometry.dat");
  const std::string truth = read_file(cut / "Robot3_Groundtruth.dat");
  const double end_s = std::max(first_time(odometry), first_time(truth)) + kMrclamSeedSpanS;
  const std::vector<std::string> files = {
      read_file(cut / "Barcodes.dat"), read_file(cut / "Landmark_Groundtruth.dat"),
      cut_timed_file(odometry, end_s),
      cut_timed_file(read_file(cut / "Robot3_Measurement.dat"), end_s),
      cut_timed_file(truth, end_s)};
  std::string bundle;
  for (const std::string& f : files) bundle += f + fuzz::kMrclamBundleSeparator;
  fs::create_directories(out / "mrclam");
  write_file(out / "mrclam" / "mrclam_cut.bundle", bundle);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_seeds SOURCE_DIR OUT_DIR\n");
    return 2;
  }
  try {
    write_scenario_seeds(argv[1], argv[2]);
    write_mrclam_seed(argv[1], argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
