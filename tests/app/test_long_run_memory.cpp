// A long run's cost per step through the executable: two lengths of the same localization
// run (seed-localization.json driven round its table for longer), and the growth of the peak
// resident memory and of run.json between them divided by the extra steps. The record is kept
// compact and run.json and trajectory.csv are written a piece at a time, so the memory per step
// is about what the record holds (2 filters: about 1.7 kB, the plots' copies included), not a
// JSON tree of the whole run (8 kB per step before).
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/sanitizers.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using slamlab::testing::run_slamlab;

constexpr double kMaxResidentBytesPerStep = 3000.0;
constexpr double kMaxRunJsonBytesPerStep = 900.0;  // 851 with ekf and ukf
#if defined(SLAMLAB_UNDER_ASAN)
// ASan's quarantine and shadow memory keep freed memory resident: run.json is checked there.
constexpr bool kResidentMemoryMeaningful = false;
#else
constexpr bool kResidentMemoryMeaningful = true;
#endif

long children_peak_rss_kib() {
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  return usage.ru_maxrss;  // the largest waited-for child (and its descendants) so far
}

TEST(LongRun, ResidentMemoryAndRunJsonGrowByAFewKilobytesPerStep) {
  SLAMLAB_NORMAL_BUILD_ONLY("the soak tests run long runs");
  const fs::path dir = slamlab::testing::fresh_test_dir("slamlab_long_run_");
  std::ifstream in(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/seed-localization.json");
  nlohmann::json scenario = nlohmann::json::parse(in);
  scenario["path"]["loops"] = 1000;  // the duration ends the run
  struct Length {
    double duration_s;
    int steps;
    long peak_kib = 0;
    std::uintmax_t run_json_bytes = 0;
  };
  Length lengths[] = {{1000.0, 10'001}, {5000.0, 50'001}};  // dt 0.1 s
  for (Length& l : lengths) {
    scenario["duration"] = l.duration_s;
    const fs::path file = dir / "long.json";
    std::ofstream(file) << scenario.dump();
    const fs::path out = dir / ("out" + std::to_string(l.steps));
    // Children run one after another, the shorter first: the peak after each is its own.
    const auto result = run_slamlab(
        {"run", file.string(), "--no-frames", "--out", out.string(), "--progress", "never"}, dir);
    ASSERT_EQ(result.status, 0) << result.err;
    l.peak_kib = children_peak_rss_kib();
    l.run_json_bytes = fs::file_size(out / "run.json");
    const nlohmann::json metrics =
        nlohmann::json::parse(slamlab::testing::read_file(out / "metrics.json"));
    ASSERT_EQ(metrics.at("steps").get<int>(), l.steps);
  }
  const double extra_steps = lengths[1].steps - lengths[0].steps;
  const double rss_per_step = 1024.0 * (lengths[1].peak_kib - lengths[0].peak_kib) / extra_steps;
  const double json_per_step =
      static_cast<double>(lengths[1].run_json_bytes - lengths[0].run_json_bytes) / extra_steps;
  std::printf(
      "peak resident %ld KiB at %d steps, %ld KiB at %d: %.0f bytes per step; "
      "run.json %.0f bytes per step\n",
      lengths[0].peak_kib, lengths[0].steps, lengths[1].peak_kib, lengths[1].steps, rss_per_step,
      json_per_step);
  if (kResidentMemoryMeaningful) {
    EXPECT_LE(rss_per_step, kMaxResidentBytesPerStep);
  }
  EXPECT_LE(json_per_step, kMaxRunJsonBytesPerStep);
  fs::remove_all(dir);
}

}  // namespace
