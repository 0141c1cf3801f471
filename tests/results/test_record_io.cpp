// run.json: a record written and read back is the same, and a closed set (the problem, a
// track's status) read as text accepts its own words only, naming the file and the key.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "results/record_io.hpp"

namespace {

using namespace slamlab;

RunRecord small_record() {
  RunRecord r;
  r.scenario_name = "tiny";
  r.problem = Problem::kLocalization;
  r.seed = 3;
  r.dt_s = 0.1;
  r.t_s = {0.0, 0.1};
  r.true_pose = {Pose2::Zero(), Pose2(0.01, 0.0, 0.0)};
  r.command = {Control{}, Control{0.1, 0.0}};
  r.scan = {Scan{}, Scan{}};
  FilterTrack t;
  t.name = "ekf";
  t.mean = {Pose2::Zero(), Pose2(0.0100000000000000002, 0.0, 1e-17)};
  t.pose_cov = {Eigen::Matrix3d::Identity() * 1e-4, Eigen::Matrix3d::Identity() * 2e-4};
  t.status = TrackStatus::kDiverged;
  t.reason = "innovation covariance is not positive definite";
  t.diverged_step = 1;
  r.filters.push_back(t);
  return r;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(RecordIo, RoundTripKeepsProblemStatusAndNumbers) {
  const RunRecord r = small_record();
  const RunRecord back = record_from_json(record_to_json(r), "run.json");
  EXPECT_EQ(back.problem, Problem::kLocalization);
  ASSERT_EQ(back.filters.size(), 1u);
  EXPECT_EQ(back.filters[0].status, TrackStatus::kDiverged);
  EXPECT_EQ(back.filters[0].reason, r.filters[0].reason);
  EXPECT_EQ(back.filters[0].mean[1], r.filters[0].mean[1]);  // bit for bit
  EXPECT_EQ(record_to_json(back), record_to_json(r));
}

TEST(RecordIo, RoundTripKeepsTheNisAndItsUndefinedSteps) {
  RunRecord r = small_record();
  r.filters[0].nis = {std::numeric_limits<double>::quiet_NaN(), 2.0000000000000004};
  r.filters[0].nis_dof = {0, 4};
  const std::string text = record_to_json(r);
  const RunRecord back = record_from_json(text, "run.json");
  ASSERT_EQ(back.filters[0].nis.size(), 2u);
  EXPECT_TRUE(std::isnan(back.filters[0].nis[0]));  // written as null
  EXPECT_EQ(back.filters[0].nis[1], r.filters[0].nis[1]);
  EXPECT_EQ(back.filters[0].nis_dof, r.filters[0].nis_dof);
  EXPECT_EQ(record_to_json(back), text);
  // One entry per step that ran, or the file is refused naming the key.
  try {
    record_from_json(replaced(text, "\"nis_dof\":[0,4]", "\"nis_dof\":[0]"), "run.json");
    ADD_FAILURE() << "a short nis_dof was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("run.json: filters[0].nis_dof"), std::string::npos)
        << e.what();
  }
}

// Whether a track's landmark ids count sightings (FastSLAM): written only where true, read
// back, and anything but true or false refused naming the key.
TEST(RecordIo, RoundTripKeepsWhetherLandmarkIdsAreSightingOrdinals) {
  RunRecord r = small_record();
  const std::string without = record_to_json(r);
  EXPECT_EQ(without.find("landmark_ids_are_sighting_ordinals"), std::string::npos);
  EXPECT_FALSE(record_from_json(without, "run.json").filters[0].landmark_ids_are_sighting_ordinals);
  r.filters[0].landmark_ids_are_sighting_ordinals = true;
  const std::string text = record_to_json(r);
  const RunRecord back = record_from_json(text, "run.json");
  EXPECT_TRUE(back.filters[0].landmark_ids_are_sighting_ordinals);
  EXPECT_EQ(record_to_json(back), text);
  try {
    record_from_json(replaced(text, "\"landmark_ids_are_sighting_ordinals\":true",
                              "\"landmark_ids_are_sighting_ordinals\":1"),
                     "run.json");
    ADD_FAILURE() << "a number was accepted for a flag";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("filters[0].landmark_ids_are_sighting_ordinals"),
              std::string::npos)
        << e.what();
  }
}

TEST(RecordIo, WritesTheSpecsWords) {
  const std::string text = record_to_json(small_record());
  EXPECT_NE(text.find("\"localization\""), std::string::npos);
  EXPECT_NE(text.find("\"diverged\""), std::string::npos);
}

TEST(RecordIo, UnknownModeOrStatusIsRefusedNamingFileAndKey) {
  const std::string text = record_to_json(small_record());
  try {
    record_from_json(replaced(text, "\"localization\"", "\"mapping\""), "out/run.json");
    FAIL() << "an unknown mode was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("out/run.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mode"), std::string::npos) << e.what();
  }
  try {
    record_from_json(replaced(text, "\"diverged\"", "\"lost\""), "out/run.json");
    FAIL() << "an unknown status was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("status"), std::string::npos) << e.what();
  }
}

}  // namespace
