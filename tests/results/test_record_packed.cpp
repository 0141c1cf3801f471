// run.json's packed per-step numbers (version 2: a filter's mean, pose covariance and NIS as
// lists of base64 strings of little-endian float64, at most 1 MiB each): the bits come back
// whatever they are, a symmetric covariance costs its upper triangle, version 1's JSON numbers are
// still read to the same record, and a damaged packing is refused naming the file and the key.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "results/record_io.hpp"
#include "results/record_refusal.hpp"

namespace {

using namespace slamlab;

std::uint64_t bits_of(double x) {
  std::uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

RunRecord record_of(int steps) {
  RunRecord r;
  r.scenario_name = "packed";
  r.problem = Problem::kLocalization;
  r.dt_s = 0.1;
  FilterTrack t;
  t.name = "ekf";
  for (int k = 0; k < steps; ++k) {
    r.t_s.push_back(0.1 * k);
    r.true_pose.emplace_back(0.01 * k, -0.02 * k, 0.3);
    r.command.push_back(Control{0.1, 0.0});
    r.scan.emplace_back();
    // Values whose shortest decimal forms are long, and edge cases of the bits.
    t.mean.emplace_back(0.1 * k + 1e-17, k == 1 ? -0.0 : 1.0 / 3.0, k == 2 ? 4.9e-324 : -M_PI);
    Eigen::Matrix3d P;
    P << 1e-4 + k, 2e-6, -3e-7, 2e-6, 5e-4, 1.0 / 7.0, -3e-7, 1.0 / 7.0, 0.25;
    t.pose_cov.push_back(P);
    t.nis.push_back(k % 2 == 0 ? std::numeric_limits<double>::quiet_NaN() : 1.0 / (k + 3));
    t.nis_dof.push_back(k % 2 == 0 ? 0 : 2);
  }
  r.filters.push_back(t);
  return r;
}

void expect_same_track_bits(const FilterTrack& a, const FilterTrack& b) {
  ASSERT_EQ(a.mean.size(), b.mean.size());
  ASSERT_EQ(a.pose_cov.size(), b.pose_cov.size());
  ASSERT_EQ(a.nis.size(), b.nis.size());
  for (std::size_t k = 0; k < a.mean.size(); ++k) {
    for (int i = 0; i < 3; ++i) EXPECT_EQ(bits_of(a.mean[k](i)), bits_of(b.mean[k](i))) << k;
    for (int i = 0; i < 9; ++i) {
      EXPECT_EQ(bits_of(a.pose_cov[k](i)), bits_of(b.pose_cov[k](i))) << k << " " << i;
    }
    EXPECT_EQ(bits_of(a.nis[k]), bits_of(b.nis[k])) << k;
  }
  EXPECT_EQ(a.nis_dof, b.nis_dof);
}

std::string refusal(const std::string& text) { return slamlab::testing::record_refusal(text); }

// The text with filters[0][key] set to value (a DOM edit: the writer's bytes are the DOM's).
std::string with_filter_value(const std::string& text, const std::string& key,
                              const nlohmann::json& value) {
  nlohmann::json j = nlohmann::json::parse(text);
  j["filters"][0][key] = value;
  return j.dump();
}

TEST(RecordPacked, RoundTripKeepsEveryBitOfMeansCovariancesAndNis) {
  for (const int steps : {0, 1, 2, 3, 7}) {  // every base64 padding
    SCOPED_TRACE(steps);
    const RunRecord r = record_of(steps);
    const std::string text = record_to_json(r);
    const RunRecord back = record_from_json(text, "run.json");
    ASSERT_EQ(back.filters.size(), 1u);
    expect_same_track_bits(r.filters[0], back.filters[0]);
    EXPECT_EQ(record_to_json(back), text);
  }
}

TEST(RecordPacked, ALongRunsPackingIsSplitIntoStringsOfTheReadersLimit) {
  // 45,000 steps: 135,000 doubles of mean, 1.4 MB of base64, past the 1 MiB every reader
  // allows a string: two strings, the first exactly 1 MiB.
  RunRecord r = record_of(45'000);
  const std::string text = record_to_json(r);
  const nlohmann::json mean = nlohmann::json::parse(text)["filters"][0]["mean_b64"];
  ASSERT_EQ(mean.size(), 2u);
  EXPECT_EQ(mean[0].get<std::string>().size(), std::size_t{1} << 20);
  EXPECT_EQ(mean[1].get<std::string>().size(), (36'696 * 8 + 2) / 3 * 4);
  const RunRecord back = record_from_json(text, "run.json");
  expect_same_track_bits(r.filters[0], back.filters[0]);
  EXPECT_EQ(record_to_json(back), text);
  RunRecord small = record_of(1);
  small.description = std::string((1 << 20) + 1, 'x');
  EXPECT_NE(refusal(record_to_json(small))
                .find("out/run.json: description: expected a string of at most 1048576 bytes, "
                      "found a string of 1048577 bytes"),
            std::string::npos);
}

TEST(RecordPacked, ASymmetricCovarianceIsWrittenAsItsUpperTriangle) {
  const RunRecord r = record_of(5);
  const nlohmann::json j = nlohmann::json::parse(record_to_json(r));
  EXPECT_EQ(j.at("version"), 2);
  const nlohmann::json& f = j.at("filters").at(0);
  EXPECT_TRUE(f.at("pose_cov_symmetric").get<bool>());
  // 6 float64 a step, 4 base64 characters per 3 bytes.
  EXPECT_EQ(f.at("pose_cov_b64").at(0).get<std::string>().size(), (5 * 6 * 8 + 2) / 3 * 4);
  EXPECT_EQ(f.at("mean_b64").at(0).get<std::string>().size(), (5 * 3 * 8 + 2) / 3 * 4);
  EXPECT_FALSE(f.contains("mean") || f.contains("pose_cov") || f.contains("nis"));
}

TEST(RecordPacked, AnAsymmetricCovarianceKeepsAllNineEntries) {
  RunRecord r = record_of(4);
  r.filters[0].pose_cov[2](0, 1) = std::nextafter(r.filters[0].pose_cov[2](1, 0), 1.0);
  const std::string text = record_to_json(r);
  EXPECT_FALSE(nlohmann::json::parse(text)["filters"][0]["pose_cov_symmetric"].get<bool>());
  const RunRecord back = record_from_json(text, "run.json");
  expect_same_track_bits(r.filters[0], back.filters[0]);
  EXPECT_NE(bits_of(back.filters[0].pose_cov[2](0, 1)), bits_of(back.filters[0].pose_cov[2](1, 0)));
}

TEST(RecordPacked, VersionOneNumbersReadToTheSameRecord) {
  const RunRecord r = record_of(3);
  nlohmann::json j = nlohmann::json::parse(record_to_json(r));
  j["version"] = 1;
  nlohmann::json& f = j["filters"][0];
  const FilterTrack& t = r.filters[0];
  nlohmann::json mean = nlohmann::json::array(), cov = nlohmann::json::array(),
                 nis = nlohmann::json::array();
  for (std::size_t k = 0; k < t.mean.size(); ++k) {
    mean.push_back({t.mean[k](0), t.mean[k](1), t.mean[k](2)});
    nlohmann::json rows = nlohmann::json::array();
    for (int row = 0; row < 3; ++row) {
      rows.push_back({t.pose_cov[k](row, 0), t.pose_cov[k](row, 1), t.pose_cov[k](row, 2)});
    }
    cov.push_back(rows);
    nis.push_back(std::isnan(t.nis[k]) ? nlohmann::json(nullptr) : nlohmann::json(t.nis[k]));
  }
  for (const char* key : {"mean_b64", "pose_cov_b64", "pose_cov_symmetric", "nis_b64"}) {
    f.erase(key);
  }
  f["mean"] = mean;
  f["pose_cov"] = cov;
  f["nis"] = nis;
  const RunRecord back = record_from_json(j.dump(), "run.json");
  expect_same_track_bits(t, back.filters[0]);
  // Written again, it is version 2.
  EXPECT_EQ(record_to_json(back), record_to_json(r));
  j["version"] = 3;
  EXPECT_NE(refusal(j.dump()).find("out/run.json: version: expected 1 to 2, found 3"),
            std::string::npos);
}

TEST(RecordPacked, ADamagedPackingIsRefusedNamingTheKey) {
  const std::string text = record_to_json(record_of(2));
  const nlohmann::json f = nlohmann::json::parse(text)["filters"][0];
  const std::string mean = f["mean_b64"][0];
  const std::string cov = f["pose_cov_b64"][0];
  const double inf = std::numeric_limits<double>::infinity();
  RunRecord with_inf = record_of(2);
  with_inf.filters[0].mean[1](0) = inf;
  const std::string inf_mean =
      nlohmann::json::parse(record_to_json(with_inf))["filters"][0]["mean_b64"][0];
  RunRecord with_nan = record_of(2);
  with_nan.filters[0].pose_cov[0](2, 2) = std::nan("");
  const std::string nan_cov =
      nlohmann::json::parse(record_to_json(with_nan))["filters"][0]["pose_cov_b64"][0];
  const auto packed = [](const std::string& chunk) { return nlohmann::json::array({chunk}); };
  const struct {
    const char* key;
    nlohmann::json value;
    const char* message;
  } cases[] = {
      {"mean_b64", "x", "filters[0].mean_b64: expected a list, found \"x\""},
      {"mean_b64", nlohmann::json::array({1}),
       "filters[0].mean_b64[0]: expected a base64 string, found 1"},
      {"mean_b64", packed(mean.substr(0, mean.size() - 1)),
       "filters[0].mean_b64[0]: expected a length that is a multiple of 4, found 63 characters"},
      {"mean_b64", packed("*" + mean.substr(1)),
       "filters[0].mean_b64[0]: expected base64 characters, found \"*\" at offset 0"},
      {"mean_b64", packed("AAAAAAAAAAAAAAAAAAAAAA=="),  // two zeros
       "filters[0].mean_b64: expected 3 float64 (pose (x, y, theta)) per step, found 2 values"},
      {"mean_b64", nlohmann::json::array(),
       "filters[0].pose_cov_b64: expected 6 float64 per step for 0 steps, found 12 values"},
      {"pose_cov_b64", packed(cov.substr(0, 64)),
       "filters[0].pose_cov_b64: expected 6 float64 (covariance upper triangle) per step for 2 "
       "steps, found 6 values"},
      {"pose_cov_symmetric", false,
       "filters[0].pose_cov_b64: expected 9 float64 (covariance) per step for 2 steps, found 12 "
       "values"},
      {"pose_cov_symmetric", 1, "filters[0].pose_cov_symmetric: expected true or false, found 1"},
      {"mean_b64", packed(inf_mean),
       "filters[0].mean_b64: expected finite numbers at step 1, found inf"},
      {"pose_cov_b64", packed(nan_cov),
       "filters[0].pose_cov_b64: expected finite numbers at step 0, found NaN"},
      {"nis_b64", packed("AAAAAAA="),
       "filters[0].nis_b64[0]: expected whole float64 values, found 5 bytes"},
      {"nis_b64", packed("AAAAAAAAAAA="),  // one zero
       "filters[0].nis_b64: expected 1 float64 (NIS value) per step for 2 steps, found 1 values"},
  };
  for (const auto& c : cases) {
    const std::string message = refusal(with_filter_value(text, c.key, c.value));
    EXPECT_NE(message.find(std::string("out/run.json: ") + c.message), std::string::npos)
        << c.key << ": " << message;
  }
}

}  // namespace
