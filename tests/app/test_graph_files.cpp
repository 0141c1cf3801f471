// `slamlab graph FILE` and `--export tum,g2o`, run as a user runs them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/temp_dir.hpp"

namespace slamlab {
namespace {

namespace fs = std::filesystem;
using slamlab::testing::read_file;
using slamlab::testing::run_slamlab;

class GraphFiles : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = slamlab::testing::fresh_test_dir("slamlab_graph_"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// The TUM trajectory format as evo reads it, strictly: eight numbers separated by single
// blanks, nothing before or after, a unit quaternion, times increasing.
void expect_strict_tum(const std::string& text, std::size_t expected_lines) {
  ASSERT_FALSE(text.empty());
  ASSERT_EQ(text.back(), '\n');
  const std::regex number(R"([-+]?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?)");
  const std::vector<std::string> lines = lines_of(text);
  ASSERT_EQ(lines.size(), expected_lines);
  double last_t = -1.0;
  for (const std::string& line : lines) {
    ASSERT_FALSE(line.empty());
    ASSERT_NE(line.front(), ' ') << line;
    ASSERT_NE(line.back(), ' ') << line;
    ASSERT_EQ(line.find("  "), std::string::npos) << line;
    ASSERT_EQ(line.find('\t'), std::string::npos) << line;
    std::istringstream in(line);
    std::vector<double> v;
    std::string field;
    while (in >> field) {
      ASSERT_TRUE(std::regex_match(field, number)) << field << " in " << line;
      v.push_back(std::stod(field));
    }
    ASSERT_EQ(v.size(), 8u) << line;
    EXPECT_GT(v[0], last_t);
    last_t = v[0];
    EXPECT_EQ(v[3], 0.0);
    EXPECT_EQ(v[4], 0.0);
    EXPECT_EQ(v[5], 0.0);
    EXPECT_NEAR(v[6] * v[6] + v[7] * v[7], 1.0, 1e-8) << line;
  }
}

TEST_F(GraphFiles, RunExportsTumForEveryEstimatorAndAG2oGraphThatSolves) {
  const fs::path out = dir_ / "run";
  const auto r = run_slamlab(
      {"run", std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/seed-slam.json", "--filters",
       "ekf,graph", "--no-frames", "--out", out.string(), "--export", "tum,g2o"},
      dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json run = nlohmann::json::parse(read_file(out / "run.json"));
  const std::size_t steps = run.at("steps").size();
  for (const char* f : {"ekf", "graph"}) {
    SCOPED_TRACE(f);
    expect_strict_tum(read_file(out / "export" / (std::string(f) + ".tum")), steps);
  }
  // The exported graph is read and solved by `slamlab graph`.
  const auto g = run_slamlab(
      {"graph", (out / "export" / "run.g2o").string(), "--out", (dir_ / "solved").string()}, dir_);
  ASSERT_EQ(g.status, 0) << g.err;
  const nlohmann::json solve = nlohmann::json::parse(read_file(dir_ / "solved" / "solve.json"));
  EXPECT_TRUE(solve.at("converged").get<bool>());
  EXPECT_EQ(solve.at("landmarks").get<int>(), 6);
  EXPECT_LT(solve.at("final_cost").get<double>(), solve.at("initial_cost").get<double>());
  EXPECT_TRUE(fs::exists(dir_ / "solved" / "graph.png"));
  const std::vector<std::string> marks = lines_of(read_file(dir_ / "solved" / "landmarks.csv"));
  ASSERT_EQ(marks.size(), 7u);
  EXPECT_EQ(marks[0], "id,x_m,y_m,var_x_m2,cov_xy_m2,var_y_m2");
}

TEST_F(GraphFiles, BadGraphLinesExit2NamingFileAndLineAndWriteNothing) {
  const fs::path file = dir_ / "bad.g2o";
  std::ofstream(file)
      << "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 zero 1 0 0 1 0 1\n";
  const fs::path out = dir_ / "out";
  const auto r = run_slamlab({"graph", file.string(), "--out", out.string()}, dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(file.string() + ":3: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'zero'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  const auto missing = run_slamlab({"graph", (dir_ / "none.g2o").string()}, dir_);
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("none.g2o"), std::string::npos) << missing.err;
  const auto loss = run_slamlab({"graph", file.string(), "--robust", "tukey"}, dir_);
  EXPECT_EQ(loss.status, 2);
  EXPECT_NE(loss.err.find("tukey"), std::string::npos) << loss.err;
  const auto export_bad = run_slamlab(
      {"run", std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/seed-slam.json", "--export", "csv"},
      dir_);
  EXPECT_EQ(export_bad.status, 2);
}

TEST_F(GraphFiles, SolvesAVictoriaParkCut) {
  // The first lines of victoria_park.txt (its format; the whole file is the benchmark's).
  const fs::path file = dir_ / "vp.txt";
  std::ofstream(file) << "ODOMETRY 0 1 0.5 0 0.01 0.0001 0 0 4e-06 0 4e-06\n"
                         "ODOMETRY 1 2 0.5 0 0.01 0.0001 0 0 4e-06 0 4e-06\n"
                         "LANDMARK 2 3 10.0 -3.0 0.4 0 0.4\n"
                         "ODOMETRY 2 4 0.5 0 0.01 0.0001 0 0 4e-06 0 4e-06\n"
                         "LANDMARK 4 3 9.6 -2.9 0.4 0 0.4\n";
  const auto r = run_slamlab(
      {"graph", file.string(), "--out", (dir_ / "vp").string(), "--robust", "huber:2"}, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json solve = nlohmann::json::parse(read_file(dir_ / "vp" / "solve.json"));
  EXPECT_EQ(solve.at("poses").get<int>(), 4);
  EXPECT_EQ(solve.at("landmarks").get<int>(), 1);
  EXPECT_EQ(solve.at("robust_loss").get<std::string>(), "huber");
  EXPECT_TRUE(solve.at("converged").get<bool>());
}

}  // namespace
}  // namespace slamlab
