// The Victoria Park reader on the cut of the raw files in tests/data/victoria (the first 12 s:
// the car starts, 442 DRS lines, 53 laser scans, 44 GPS fixes), and one malformed line per
// file in a copy of it: exit-2 errors name the file and the line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/angles.hpp"
#include "record/run_loop.hpp"
#include "replay/input_error.hpp"
#include "replay/replay.hpp"
#include "replay/victoria.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using slamlab::ReplayInput;
using slamlab::ReplayInputError;
using slamlab::VictoriaReadStats;

const std::string kCut = SLAMLAB_TEST_DATA_DIR "/victoria";

TEST(VictoriaReader, ReadsTheCut) {
  VictoriaReadStats stats;
  const ReplayInput in = slamlab::read_victoria(kCut, {}, &stats);
  EXPECT_EQ(stats.control_lines, 442);
  EXPECT_EQ(static_cast<int>(in.controls.size()), 442);
  EXPECT_EQ(stats.detections, 498);
  EXPECT_EQ(stats.scans, 53);
  EXPECT_EQ(stats.gps_fixes, 44);
  EXPECT_EQ(stats.manager_lines, 442 + 44 + stats.manager_scans);
  EXPECT_EQ(stats.manager_scans, stats.scans);  // no empty scan in the cut
  EXPECT_EQ(static_cast<int>(in.sightings.size()), 498 - stats.detections_out_of_range);
  EXPECT_GT(stats.detections_out_of_range, 0);
  ASSERT_TRUE(in.motion);
  EXPECT_EQ(in.motion->name(), "car");
  EXPECT_TRUE(in.truth.empty());
  // First DRS line "0.973 0.000 -0.0011": encoder speed and steering angle.
  EXPECT_EQ(in.controls.front().t_s, 0.973);
  EXPECT_EQ(in.controls.front().u.v_mps, 0.0);
  EXPECT_EQ(in.controls.front().u.omega_radps, -0.0011);
  // First trunk "0.852 20.46202 0.88575": the file's pi/2 is straight ahead.
  EXPECT_EQ(in.sightings.front().t_s, 0.852);
  EXPECT_EQ(in.sightings.front().z.range_m, 20.46202);
  EXPECT_NEAR(in.sightings.front().z.bearing_rad, 0.88575 - 0.5 * slamlab::kPi, 1e-15);
  EXPECT_EQ(in.sightings.front().z.landmark_id, -1);
  for (const auto& s : in.sightings) {
    EXPECT_GE(s.z.range_m, 5.0);
    EXPECT_LE(s.z.range_m, 70.0);
    EXPECT_LE(std::abs(s.z.bearing_rad), 0.5 * slamlab::kPi + 1e-12);
  }
  // GPS.txt's last line of the cut is "9.409 7.45 9.84": read as (column 3, column 2), the
  // handedness of the car model's frame (victoria.cpp).
  EXPECT_EQ(in.position_fixes.back().position_m, Eigen::Vector2d(9.84, 7.45));
}

TEST(VictoriaReader, RangeWindowIsAnOption) {
  VictoriaReadStats all, narrow;
  slamlab::read_victoria(kCut, {0.0, 1000.0}, &all);
  slamlab::read_victoria(kCut, {10.0, 30.0}, &narrow);
  EXPECT_EQ(all.detections_out_of_range, 0);
  EXPECT_GT(narrow.detections_out_of_range, 0);
  EXPECT_EQ(all.detections, narrow.detections);
}

TEST(VictoriaReader, ReplayHasNoTruthButGpsFixes) {
  const ReplayInput in = slamlab::read_victoria(kCut);
  slamlab::ReplayOptions options = slamlab::victoria_replay_options({});
  const slamlab::RunInputs inputs = slamlab::replay_inputs(in, options);
  EXPECT_FALSE(inputs.record.has_truth);
  EXPECT_EQ(inputs.setup.motion->name(), "car");
  EXPECT_FALSE(inputs.record.reference_fixes.empty());
  for (const auto& f : inputs.record.reference_fixes) {
    EXPECT_GE(f.t_s, inputs.record.t_s.front());
    EXPECT_LE(f.t_s, inputs.record.t_s.back());
  }
}

// A copy of the cut with line `line` (1-based) of `file` replaced.
class BrokenVictoria : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = slamlab::testing::fresh_test_dir("slamlab_victoria_");
    for (const char* f : {"DRS.txt", "measurements.dat", "GPS.txt", "Sensors_manager.txt"})
      fs::copy_file(fs::path(kCut) / f, dir_ / f);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void replace_line(const std::string& file, int line, const std::string& text) {
    std::ifstream in(dir_ / file, std::ios::binary);
    std::stringstream out;
    std::string l;
    for (int n = 1; std::getline(in, l); ++n) out << (n == line ? text : l) << "\n";
    in.close();
    std::ofstream(dir_ / file, std::ios::binary) << out.str();
  }
  // The error's message, which must name the file and the line.
  std::string error_of(const std::string& file, int line) {
    try {
      slamlab::read_victoria(dir_.string());
    } catch (const ReplayInputError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_NE(std::string(e.what()).find(file + ":" + std::to_string(line)), std::string::npos)
          << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no error for " << file << ":" << line;
    return "";
  }
  fs::path dir_;
};

TEST_F(BrokenVictoria, BadLinesNameFileAndLine) {
  replace_line("DRS.txt", 7, "1.123\t0.5");
  EXPECT_NE(error_of("DRS.txt", 7).find("columns"), std::string::npos);
  TearDown();
  SetUp();
  replace_line("measurements.dat", 20, "2.0 12.0 abc 0.3");
  error_of("measurements.dat", 20);
  TearDown();
  SetUp();
  replace_line("GPS.txt", 3, "0.5 1.0 2.0");  // earlier than line 2
  EXPECT_NE(error_of("GPS.txt", 3).find("before"), std::string::npos);
  TearDown();
  SetUp();
  replace_line("Sensors_manager.txt", 5, "1.023\t2\t9");  // DRS record 3 expected
  EXPECT_NE(error_of("Sensors_manager.txt", 5).find("record 3"), std::string::npos);
  TearDown();
  SetUp();
  replace_line("DRS.txt", 2, "0.998 0.0 -3.0");  // steering angle out of range
  error_of("DRS.txt", 2);
}

TEST_F(BrokenVictoria, MissingFileIsNamed) {
  fs::remove(dir_ / "GPS.txt");
  try {
    slamlab::read_victoria(dir_.string());
    ADD_FAILURE() << "no error";
  } catch (const ReplayInputError& e) {
    EXPECT_NE(std::string(e.what()).find("GPS.txt"), std::string::npos) << e.what();
  }
}

}  // namespace

// Most of a replay's steps are control events (40 Hz) between laser scans (4.7 Hz): their
// empty scans must not count as misses of the landmarks in view, or pruning removes every
// tree before the next scan can pair with it (then about a third of the cut's sightings
// paired, and 11 trees stayed mapped).
TEST(VictoriaReplay, EkfPairsMostSightingsAndKeepsItsTrees) {
  const ReplayInput in = slamlab::read_victoria(kCut);
  const slamlab::ReplayOptions options = slamlab::victoria_replay_options({});
  slamlab::RunLoopOptions loop;
  loop.estimators = options.estimators();
  const slamlab::RunRecord r = slamlab::run_estimators(slamlab::replay_inputs(in, options), loop);
  ASSERT_FALSE(r.filters.empty());
  const slamlab::FilterTrack& ekf = r.filters.front();
  ASSERT_EQ(ekf.name, "ekf");
  ASSERT_EQ(ekf.status, slamlab::TrackStatus::kOk);
  int sightings = 0, matched = 0;
  for (const auto& step : ekf.association) {
    for (const auto& a : step) {
      ++sightings;
      matched += a.kind == slamlab::SightingAssociation::Kind::kMatched;
    }
  }
  ASSERT_GT(sightings, 400);
  EXPECT_GE(matched, 0.8 * sightings) << matched << " of " << sightings;
  ASSERT_FALSE(ekf.snapshots.empty());
  EXPECT_GE(ekf.snapshots.back().landmarks.size(), 18u);
}

// Misses count only where the laser plausibly detects a trunk: within 40 m, or the reader's
// maximum range when that is nearer.
TEST(VictoriaReplay, PruningCountsMissesWithinFortyMetres) {
  slamlab::VictoriaReadOptions read;
  EXPECT_EQ(slamlab::victoria_replay_options(read).association.sensor_range_m, 40.0);
  EXPECT_EQ(slamlab::victoria_replay_options(read).association.sensor_min_range_m, 5.0);
  read.max_range_m = 30.0;
  EXPECT_EQ(slamlab::victoria_replay_options(read).association.sensor_range_m, 30.0);
}
