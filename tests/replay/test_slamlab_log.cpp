// The slamlab log reader: what it refuses (each with the file and the line), what a
// version 1 log defaults to, and a written log read back with every setting.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "replay/input_error.hpp"
#include "replay/replay.hpp"
#include "replay/slamlab_log.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace slamlab;

class SlamlabLogReader : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = slamlab::testing::fresh_test_dir("slamlab_log_reader_"); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text) const {
    const fs::path path = dir_ / "test.log";
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }

  // The message of the refusal of `text`, checked to name the file and `line`.
  std::string refusal(const std::string& text, int line) const {
    const std::string path = write(text);
    try {
      read_slamlab_log(path);
    } catch (const ReplayInputError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "accepted:\n" << text;
    return "";
  }

  fs::path dir_;
};

const std::string kHead = "slamlab-log 2\n";
const std::string kEvents = "u 0 0.1 0\nz 0.5 1 1.0 0.1\nend 1\n";

TEST_F(SlamlabLogReader, RefusesWhatTheScenarioRefuses) {
  EXPECT_NE(refusal(kHead + "unscented 1 2 -3\n" + kEvents, 2).find("kappa"), std::string::npos);
  EXPECT_NE(refusal(kHead + "landmark 1 0 0\nlandmark 1 2 2\n" + kEvents, 3).find("twice"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + "u 0 0.1 0\nz 0.5 1 -1.0 0.1\nend 1\n", 3).find("from 0 to 1e6"),
            std::string::npos);
  for (const char* name : {"..", ".", "a/b", "a\\b", "a\x01"}) {
    EXPECT_NE(refusal(kHead + "name " + name + "\n" + kEvents, 2).find("names a folder"),
              std::string::npos)
        << name;
  }
  EXPECT_NE(refusal(kHead + "particles 0 0.5\n" + kEvents, 2).find("particle"), std::string::npos);
  EXPECT_NE(refusal(kHead + "confirm 0 1\n" + kEvents, 2).find("confirm_sightings"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + "confirm 3 -1\n" + kEvents, 2).find("confirm_window_s"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + "innovation_gate 1.5 5\n" + kEvents, 2).find("gate"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + "association_gates 0.99 0.5\n" + kEvents, 2).find("new_landmark"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + "association wild\n" + kEvents, 2).find("association method"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + "filters ekf ekf\n" + kEvents, 2).find("twice"), std::string::npos);
  EXPECT_NE(refusal(kHead + "filters ekf kalman\n" + kEvents, 2).find("expected an estimator name"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + "sensor_cov 1 0.5 0 1\n" + kEvents, 2).find("symmetric"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + "sensor_cov -1 0 0 1\n" + kEvents, 2).find("semi-definite"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + "seed 1\nseed 2\n" + kEvents, 3).find("first at line 2"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + "slamlab-log 2\n" + kEvents, 2).find("unknown keyword"),
            std::string::npos);
  EXPECT_NE(refusal("slamlab-log 3\n" + kEvents, 1).find("version"), std::string::npos);
  EXPECT_NE(refusal(kHead + "u 0 0.1 0\nz 0.5 1 1.0 0.1 -2\nend 1\n", 3).find("signature"),
            std::string::npos);
  // The scenario's step rule for dt (duration / dt at most 10^7), here over the log's span.
  EXPECT_NE(refusal(kHead + "dt 1e-300\n" + kEvents, 2)
                .find("dt: expected at most 10000000 steps of it from the first command to the "
                      "end, found 1.00e+300"),
            std::string::npos);
  EXPECT_NO_THROW(read_slamlab_log(write(kHead + "dt 1e-7\n" + kEvents)));
}

TEST_F(SlamlabLogReader, RefusesALogWithoutItsEnd) {
  // Cut at a line boundary: the lines left are well formed, the end record is gone.
  const std::string why = refusal(kHead + "# comment\nu 0 0.1 0\nz 0.5 1 1.0 0.1\n\n", 0);
  EXPECT_NE(why.find("truncated after line 4"), std::string::npos) << why;
}

TEST_F(SlamlabLogReader, VersionOneLogTakesTheDefaults) {
  const ReplayInput log =
      read_slamlab_log(write("slamlab-log 1\nmode slam\nlandmark 1 2 3\n" + kEvents));
  EXPECT_TRUE(log.filters.empty());
  EXPECT_FALSE(log.association);
  EXPECT_FALSE(log.particles);
  EXPECT_FALSE(log.sightings.front().truth);
  EXPECT_EQ(log.landmarks.front().signature, 0);
  const ReplayOptions o = log_replay_options(log);
  EXPECT_EQ(o.estimators(), (std::vector<std::string>{"ekf", "dr"}));
  EXPECT_EQ(o.association.method, AssociationMethod::kKnown);
  EXPECT_EQ(o.particles.count, ParticleParams{}.count);
  EXPECT_EQ(o.gate_probability, mrclam_noise_defaults().gate_probability);
}

TEST_F(SlamlabLogReader, NamesWithSpacesAndPercentSignsReadBack) {
  // Any name a scenario accepts (one path component) comes back as written.
  for (const char* name : {"seed run", " two  spaces ", "100%", "a%20b", "%", "x%2"}) {
    ReplayInput in;
    in.name = name;
    in.controls = {{0.0, Control{0.1, 0.0}}};
    in.end_s = 0.1;
    const std::string text = slamlab_log_text(in);
    EXPECT_EQ(read_slamlab_log(write(text)).name, name) << text;
  }
  // A name line of two fields (a space not escaped) is refused, saying how to write it.
  EXPECT_NE(refusal(kHead + "name seed run\n" + kEvents, 2).find("%20"), std::string::npos);
}

TEST_F(SlamlabLogReader, WrittenSettingsReadBack) {
  ReplayInput in;
  in.name = "clutter-run";
  in.seed = 42;
  in.problem = Problem::kSlam;
  in.filters = {"ekf", "fastslam2"};
  in.sensor_max_range_m = 0.5;
  in.dt_s = 0.1;
  in.innovation_gate = InnovationGateParams{0.95, 3};
  AssociationParams a;
  a.method = AssociationMethod::kNearest;
  a.pairing_gate_probability = 0.95;
  a.new_landmark_probability = 0.999;
  a.use_signature = false;
  a.candidate_range_m = 0.75;
  a.sensor_range_m = 0.5;
  a.jcbb_max_nodes = 77;
  a.prune_misses = 4;
  in.association = a;
  in.association_by_estimator = {{"fastslam2", AssociationMethod::kJcbb}};
  in.particles = ParticleParams{123, 0.25};
  in.provisional = ProvisionalParams{4, 1.5};
  in.landmarks = {{3, 1.0, 2.0, 7}};
  in.waypoints_m = {{0.5, 0.25}};
  in.controls = {{0.0, Control{0.1, 0.2}}};
  in.sightings = {{0.1, Sighting{3, 0.4, 0.3, 7}, SightingTruth{false, 3}},
                  {0.1, Sighting{3, 0.2, -0.3, 0}, SightingTruth{true, -1}}};
  in.end_s = 0.2;
  const ReplayInput out = read_slamlab_log(write(slamlab_log_text(in)));
  EXPECT_EQ(out.name, in.name);
  EXPECT_EQ(out.seed, in.seed);
  EXPECT_EQ(out.filters, in.filters);
  EXPECT_EQ(out.sensor_max_range_m, in.sensor_max_range_m);
  EXPECT_EQ(out.dt_s, in.dt_s);
  ASSERT_TRUE(out.innovation_gate);
  EXPECT_EQ(out.innovation_gate->probability, 0.95);
  EXPECT_EQ(out.innovation_gate->reopen_after, 3);
  ASSERT_TRUE(out.association);
  EXPECT_EQ(out.association->method, a.method);
  EXPECT_EQ(out.association->pairing_gate_probability, a.pairing_gate_probability);
  EXPECT_EQ(out.association->new_landmark_probability, a.new_landmark_probability);
  EXPECT_EQ(out.association->use_signature, a.use_signature);
  EXPECT_EQ(out.association->candidate_range_m, a.candidate_range_m);
  EXPECT_EQ(out.association->sensor_range_m, a.sensor_range_m);
  EXPECT_EQ(out.association->jcbb_max_nodes, a.jcbb_max_nodes);
  EXPECT_EQ(out.association->prune_misses, a.prune_misses);
  EXPECT_EQ(out.association_by_estimator, in.association_by_estimator);
  ASSERT_TRUE(out.particles);
  EXPECT_EQ(out.particles->count, 123);
  EXPECT_EQ(out.particles->resample_threshold, 0.25);
  ASSERT_TRUE(out.provisional);
  EXPECT_EQ(out.provisional->confirm_sightings, 4);
  EXPECT_EQ(out.provisional->confirm_window_s, 1.5);
  EXPECT_EQ(out.landmarks.front().signature, 7);
  EXPECT_EQ(out.waypoints_m, in.waypoints_m);
  ASSERT_EQ(out.sightings.size(), 2u);
  EXPECT_EQ(out.sightings[0].z.signature, 7);
  EXPECT_EQ(out.sightings[0].truth->landmark_id, 3);
  EXPECT_TRUE(out.sightings[1].truth->clutter);
  const ReplayOptions o = log_replay_options(out);
  EXPECT_EQ(o.estimators(), in.filters);  // exactly the run's: no dr added
  EXPECT_EQ(o.gate_probability, 0.95);
  EXPECT_EQ(o.provisional.confirm_sightings, 4);
}

}  // namespace
