// The MRCLAM reader, one test per pitfall of shared/datasets/mrclam/README.md: on the cut of
// dataset 6 in tests/data/mrclam_cut where it shows the pitfall, on tiny synthetic files in
// a temporary folder where it does not.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "core/angles.hpp"
#include "record/run_loop.hpp"
#include "replay/input_error.hpp"
#include "replay/mrclam.hpp"
#include "replay/replay.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using slamlab::MrclamReadStats;
using slamlab::ReplayInput;
using slamlab::ReplayInputError;

const std::string kCut = SLAMLAB_TEST_DATA_DIR "/mrclam_cut";

// The recorded events through the run loop, as `slamlab replay` runs them.
slamlab::RunRecord replay(const ReplayInput& in, const slamlab::ReplayOptions& options) {
  slamlab::RunLoopOptions loop;
  loop.estimators = options.estimators();
  return slamlab::run_estimators(slamlab::replay_inputs(in, options), loop);
}
const std::string kHeader =
    "# UTIAS Multi-Robot Cooperative Localization and Mapping Dataset\r\n# synthetic\r\n"
    "# format\r\n# columns\r\n";

// A synthetic dataset folder for robot 1, removed afterwards.
class FakeMrclam : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = slamlab::testing::fresh_test_dir("slamlab_fake_mrclam_");
    // Subjects 1-5 robots, 6 and 7 landmarks; barcodes chosen unlike the subjects.
    write("Barcodes.dat",
          "  1 \t  5 \r\n  2 \t 14 \r\n  3 \t 41 \r\n  4 \t 32 \r\n  5 \t 23 \r\n"
          "  6 \t 63 \r\n  7 \t 81 \r\n");
    write("Landmark_Groundtruth.dat",
          "  6 \t 2.0 \t 0.0 \t 0.0001 \t 0.0001 \r\n"
          "  7 \t 0.0 \t 2.0 \t 0.0001 \t 0.0001 \r\n");
    write("Robot1_Odometry.dat",
          "100.000 \t 0.1 \t 0.0 \r\n100.010 \t 0.1 \t 0.0 \r\n100.020 \t 0.1 \t 0.0 \r\n");
    write("Robot1_Measurement.dat", "100.010 \t 63 \t 2.0 \t 0.0 \r\n");
    write("Robot1_Groundtruth.dat",
          "99.000 \t 0.0 \t 0.0 \t 0.0 \r\n101.000 \t 0.2 \t 0.0 \t 0.0 \r\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& body, bool header = true) {
    std::ofstream(dir_ / name, std::ios::binary) << (header ? kHeader : "") << body;
  }
  ReplayInput read(MrclamReadStats* stats = nullptr) {
    return slamlab::read_mrclam(dir_.string(), 1, stats);
  }
  fs::path dir_;
};

TEST(MrclamCut, ReadsRobot3WithItsPitfalls) {
  MrclamReadStats stats;
  const ReplayInput in = slamlab::read_mrclam(kCut, 3, &stats);
  EXPECT_EQ(in.landmarks.size(), 15u);
  EXPECT_GT(stats.robot_sightings, 50);  // the cut sees the other robots often
  EXPECT_EQ(stats.odometry_repeated_times, 1);
  EXPECT_EQ(stats.out_of_order_lines, 0);
  EXPECT_GT(in.sightings.size(), 300u);
  for (const auto& o : in.sightings) {
    EXPECT_GE(o.z.landmark_id, 6);
    EXPECT_LE(o.z.landmark_id, 20);
  }
  // t = 0 at the later of the first command and the first true pose: here the command.
  EXPECT_EQ(in.controls.front().t_s, 0.0);
  EXPECT_NEAR(in.time_origin_s, 1248444187.886, 1e-6);
  EXPECT_LT(in.truth.front().t_s, 0.0);
  // Sightings sharing a timestamp stay together, in file order.
  int shared = 0;
  for (std::size_t i = 1; i < in.sightings.size(); ++i)
    shared += in.sightings[i].t_s == in.sightings[i - 1].t_s;
  EXPECT_GT(shared, 50);
}

TEST_F(FakeMrclam, MeasurementColumnIsABarcodeMappedThroughBarcodesDat) {
  // Barcode 81 is subject 7; barcode 7 would be subject 8 in dataset 6 but is nobody here.
  write("Robot1_Measurement.dat",
        "100.010 \t 81 \t 2.0 \t 1.5 \r\n100.010 \t 7 \t 2.0 \t 0.0 \r\n");
  MrclamReadStats stats;
  const ReplayInput in = read(&stats);
  ASSERT_EQ(in.sightings.size(), 1u);
  EXPECT_EQ(in.sightings[0].z.landmark_id, 7);
  EXPECT_DOUBLE_EQ(in.sightings[0].z.bearing_rad, 1.5);
  EXPECT_EQ(stats.unknown_barcodes, 1);
}

TEST_F(FakeMrclam, OtherRobotsAndMisreadsAreDropped) {
  write("Robot1_Measurement.dat",
        "100.010 \t 14 \t 1.0 \t 0.0 \r\n100.010 \t 63 \t 2.0 \t 0.0 \r\n100.010 \t 99 \t 3.0 \t "
        "0.0 \r\n");
  MrclamReadStats stats;
  const ReplayInput in = read(&stats);
  ASSERT_EQ(in.sightings.size(), 1u);
  EXPECT_EQ(in.sightings[0].z.landmark_id, 6);
  EXPECT_EQ(stats.robot_sightings, 1);
  EXPECT_EQ(stats.unknown_barcodes, 1);
}

TEST_F(FakeMrclam, RepeatedOdometryTimestampHoldsTheLastCommand) {
  write("Robot1_Odometry.dat",
        "100.000 \t 0.1 \t 0.0 \r\n100.010 \t 0.5 \t 0.0 \r\n100.010 \t 0.2 \t 0.3 \r\n100.020 \t "
        "0.1 \t 0.0 \r\n");
  MrclamReadStats stats;
  const ReplayInput in = read(&stats);
  EXPECT_EQ(stats.odometry_repeated_times, 1);
  slamlab::ReplayOptions options;
  options.filters = {"dr"};
  const slamlab::RunRecord r = replay(in, options);
  // Steps at 0, 0.01, 0.02: from 0.01 to 0.02 the command is the last one issued at 0.01.
  ASSERT_EQ(r.step_count(), 3);
  EXPECT_DOUBLE_EQ(r.command[2].v_mps, 0.2);
  EXPECT_DOUBLE_EQ(r.command[2].omega_radps, 0.3);
}

TEST_F(FakeMrclam, OutOfOrderLinesAreSorted) {
  write("Robot1_Odometry.dat",
        "100.000 \t 0.1 \t 0.0 \r\n100.020 \t 0.3 \t 0.0 \r\n100.010 \t 0.2 \t 0.0 \r\n");
  write("Robot1_Measurement.dat",
        "100.015 \t 63 \t 2.0 \t 0.0 \r\n100.005 \t 81 \t 2.0 \t 0.0 \r\n");
  MrclamReadStats stats;
  const ReplayInput in = read(&stats);
  EXPECT_EQ(stats.out_of_order_lines, 2);
  ASSERT_EQ(in.controls.size(), 3u);
  EXPECT_DOUBLE_EQ(in.controls[1].u.v_mps, 0.2);
  EXPECT_DOUBLE_EQ(in.controls[2].u.v_mps, 0.3);
  ASSERT_EQ(in.sightings.size(), 2u);
  EXPECT_EQ(in.sightings[0].z.landmark_id, 7);
}

TEST_F(FakeMrclam, EachSightingIsAppliedAtItsOwnTimeWithTheHeldCommand) {
  // Commands at 0 and 0.02 (relative); sightings at 0.005 and 0.013, between them.
  write("Robot1_Odometry.dat",
        "100.000 \t 0.1 \t 0.0 \r\n100.020 \t 0.4 \t 0.0 \r\n100.030 \t 0.0 \t 0.0 \r\n");
  write("Robot1_Measurement.dat",
        "100.005 \t 63 \t 2.0 \t 0.0 \r\n100.013 \t 81 \t 2.0 \t 1.5 \r\n");
  const ReplayInput in = read();
  slamlab::ReplayOptions options;
  options.filters = {"dr"};
  const slamlab::RunRecord r = replay(in, options);
  ASSERT_EQ(r.step_count(), 5);  // 0, 0.005, 0.013, 0.02, 0.03
  EXPECT_NEAR(r.t_s[1], 0.005, 1e-9);
  EXPECT_NEAR(r.t_s[2], 0.013, 1e-9);
  ASSERT_EQ(r.scan[1].size(), 1u);
  EXPECT_EQ(r.scan[1][0].landmark_id, 6);
  ASSERT_EQ(r.scan[2].size(), 1u);
  EXPECT_EQ(r.scan[2][0].landmark_id, 7);
  EXPECT_TRUE(r.scan[3].empty());
  for (int k = 1; k <= 3; ++k) EXPECT_DOUBLE_EQ(r.command[static_cast<std::size_t>(k)].v_mps, 0.1);
  EXPECT_DOUBLE_EQ(r.command[4].v_mps, 0.4);
  // Dead reckoning from the true start (x = 0.1) over the hold: 0.1 m/s for 0.02 s, then
  // 0.4 m/s for 0.01 s.
  EXPECT_NEAR(r.filters[0].mean.back()(0), 0.1 + 0.002 + 0.004, 1e-9);
}

TEST_F(FakeMrclam, LfLineEndingsAndBlanksReadAlike) {
  write("Robot1_Odometry.dat", "100.000 0.1 0.0\n100.010\t\t0.1   0.0\n\n100.020 0.1 0.0\n");
  const ReplayInput in = read();
  EXPECT_EQ(in.controls.size(), 3u);
}

TEST_F(FakeMrclam, ScoredOnlyWithinTheTruthSpanWithTheHeadingUnwrapped) {
  // Truth ends at 100.015, before the commands do; its heading crosses +-pi.
  write("Robot1_Groundtruth.dat",
        "99.995 \t 0.0 \t 0.0 \t 3.1 \r\n100.015 \t 0.0 \t 0.0 \t -3.1 \r\n");
  const ReplayInput in = read();
  slamlab::ReplayOptions options;
  options.filters = {"dr"};
  const slamlab::RunRecord r = replay(in, options);
  EXPECT_NEAR(r.t_s.back(), 0.015, 1e-9);
  for (std::size_t k = 0; k < r.t_s.size(); ++k) EXPECT_GT(std::abs(r.true_pose[k](2)), 3.09);
  // Halfway between the samples the heading is pi (the shorter arc), not 0.
  const auto mid = slamlab::interpolate_truth(in.truth, (in.truth[0].t_s + in.truth[1].t_s) / 2);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(std::abs((*mid)(2)), slamlab::kPi, 1e-9);
  EXPECT_FALSE(slamlab::interpolate_truth(in.truth, in.truth[1].t_s + 0.001));
}

TEST_F(FakeMrclam, MalformedLineNamesFileAndLine) {
  write("Robot1_Odometry.dat", "100.000 \t 0.1 \t 0.0 \r\n100.010 \t 0.1 \r\n");
  try {
    read();
    FAIL() << "no error";
  } catch (const ReplayInputError& e) {
    EXPECT_EQ(e.line(), 6);  // 4 header lines, then the second data line
    EXPECT_NE(std::string(e.what()).find("Robot1_Odometry.dat:6:"), std::string::npos) << e.what();
  }
  write("Robot1_Odometry.dat", "100.000 \t 0.1 \t zero \r\n");
  EXPECT_THROW(read(), ReplayInputError);
}

TEST_F(FakeMrclam, MissingFileIsNamed) {
  fs::remove(dir_ / "Robot1_Groundtruth.dat");
  try {
    read();
    FAIL() << "no error";
  } catch (const ReplayInputError& e) {
    EXPECT_NE(std::string(e.what()).find("Robot1_Groundtruth.dat"), std::string::npos) << e.what();
  }
  EXPECT_THROW(slamlab::read_mrclam((dir_ / "nowhere").string(), 1), ReplayInputError);
}

// The refusals the readers share (input_checks): each names the file, the line and what was
// expected, before anything is replayed.
std::string refusal_of(const std::function<void()>& read) {
  try {
    read();
  } catch (const ReplayInputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

TEST_F(FakeMrclam, NonPhysicalTruthIsRefusedUpFront) {
  write("Robot1_Groundtruth.dat", "99.000 \t 1e308 \t 0.0 \t 0.0 \r\n");
  const std::string message = refusal_of([&] { read(); });
  EXPECT_NE(message.find("Robot1_Groundtruth.dat:5: column 2: expected a number from -1e6 to 1e6, "
                         "found \"1e308\""),
            std::string::npos)
      << message;
  write("Landmark_Groundtruth.dat", "  6 \t -2e6 \t 0.0 \t 0.0001 \t 0.0001 \r\n");
  EXPECT_NE(refusal_of([&] { read(); }).find("Landmark_Groundtruth.dat:5: column 2"),
            std::string::npos);
}

TEST_F(FakeMrclam, ANegativeRangeIsRefused) {
  write("Robot1_Measurement.dat", "100.010 \t 63 \t -2.0 \t 0.0 \r\n");
  const std::string message = refusal_of([&] { read(); });
  EXPECT_NE(message.find("Robot1_Measurement.dat:5: column 3: expected a number from 0 to 1e6"),
            std::string::npos)
      << message;
}

TEST_F(FakeMrclam, AFolderInPlaceOfAFileIsRefused) {
  fs::remove(dir_ / "Robot1_Measurement.dat");
  fs::create_directory(dir_ / "Robot1_Measurement.dat");
  const std::string message = refusal_of([&] { read(); });
  EXPECT_NE(message.find("Robot1_Measurement.dat: expected a file, found a folder"),
            std::string::npos)
      << message;
}

TEST_F(FakeMrclam, ABarcodeGivenTwiceIsRefused) {
  write("Barcodes.dat", "  1 \t  5 \r\n  6 \t 63 \r\n  7 \t 63 \r\n");
  const std::string barcode = refusal_of([&] { read(); });
  EXPECT_NE(barcode.find("Barcodes.dat:7: column 2: expected a barcode not used before, found 63, "
                         "the barcode of line 6 as well"),
            std::string::npos)
      << barcode;
}

TEST_F(FakeMrclam, ALandmarkGivenTwiceIsRefused) {
  write("Landmark_Groundtruth.dat",
        "  6 \t 2.0 \t 0.0 \t 0.0001 \t 0.0001 \r\n  6 \t 0.0 \t 2.0 \t 0.0001 \t 0.0001 \r\n");
  const std::string subject = refusal_of([&] { read(); });
  EXPECT_NE(
      subject.find("Landmark_Groundtruth.dat:6: column 1: expected a subject not used before"),
      std::string::npos)
      << subject;
}

TEST_F(FakeMrclam, AFieldIsQuotedPrintableAndShort) {
  write("Robot1_Odometry.dat", "100.000 \t 0.1 \t 0\x01" + std::string(1000, '9') + " \r\n");
  const std::string message = refusal_of([&] { read(); });
  EXPECT_NE(message.find("column 3: expected a finite number, found \"0\\x01999"),
            std::string::npos)
      << message;
  EXPECT_LT(message.size(), 300u) << message;
}

}  // namespace

namespace {

// The folder of the fake dataset renamed as UTIAS names its folders.
TEST_F(FakeMrclam, TitleNamesTheDatasetTheRobotAndTheMode) {
  const fs::path named = dir_.parent_path() / (dir_.filename().string() + "_MRCLAM_Dataset6");
  const fs::path dataset = named / "MRCLAM_Dataset6";
  fs::create_directories(dataset);
  for (const fs::directory_entry& e : fs::directory_iterator(dir_))
    fs::copy_file(e.path(), dataset / e.path().filename());
  const ReplayInput in = slamlab::read_mrclam(dataset.string() + "/", 1);
  EXPECT_EQ(in.title, "MRCLAM dataset 6, robot 1");
  const slamlab::ReplayOptions slam =
      slamlab::mrclam_replay_options(slamlab::Problem::kSlam, slamlab::mrclam_noise_defaults());
  EXPECT_EQ(replay(in, slam).title, "MRCLAM dataset 6, robot 1, SLAM");
  const slamlab::ReplayOptions localization = slamlab::mrclam_replay_options(
      slamlab::Problem::kLocalization, slamlab::mrclam_noise_defaults());
  const slamlab::RunRecord record = replay(in, localization);
  EXPECT_EQ(record.title, "MRCLAM dataset 6, robot 1, localization");
  EXPECT_EQ(slamlab::display_title(record), record.title);
  // A folder named otherwise is named as it is.
  EXPECT_EQ(read().title, "MRCLAM dataset " + dir_.filename().string() + ", robot 1");
  fs::remove_all(named);
}

}  // namespace
