// slamlab sweep, montecarlo --shard and merge through the real executable: bad --vary
// refused with exit 2 and nothing written; a sweep cell is the Monte Carlo series of the
// scenario edited by hand; shards (also run by GNU parallel) merge to the bytes of one process;
// merge refuses parts that do not belong together.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "support/cli.hpp"
#include "support/pdf_tools.hpp"
#include "support/sanitizers.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

// Under the sanitizers the sweep's shards cover the same part and merge code.
#if defined(SLAMLAB_UNDER_ASAN)
#define SKIP_UNDER_SANITIZERS() \
  GTEST_SKIP() << "covered by SweepShardsMerge... under the sanitizers"
#else
#define SKIP_UNDER_SANITIZERS() static_cast<void>(0)
#endif
using slamlab::testing::read_file;
using slamlab::testing::run_slamlab;

const std::string kScenarios = std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/";

void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

// Runs slamlab in `cwd`, so that relative --out folders give the same command lines.
int run_in(const fs::path& cwd, const std::string& args) {
  const std::string command =
      "cd '" + cwd.string() + "' && '" SLAMLAB_EXE "' " + args + " >out.txt 2>err.txt </dev/null";
  const int raw = std::system(command.c_str());
  return (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
}

// Every file under dir (relative path -> bytes), part files and the measured runtimes aside.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel.find("_part_") != std::string::npos || rel == "sweep_runtime.csv") continue;
    out[rel] = read_file(e.path());
  }
  return out;
}

class Sweep : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = slamlab::testing::fresh_test_dir("slamlab_sweep_");
    // seed-localization cut to 15 s: a few runs in well under a second.
    std::string text = read_file(kScenarios + "seed-localization.json");
    text = std::regex_replace(text, std::regex("\"duration\": 120"), "\"duration\": 15");
    scenario_ = dir_ / "small.json";
    write_file(scenario_, text);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, scenario_;
};

TEST_F(Sweep, BadVaryIsRefusedNamingItAndWritesNothing) {
  struct Case {
    std::string vary;
    std::vector<std::string> expected;  // parts of the message
  };
  const std::vector<Case> cases = {
      {"sensor.max_rnage=0.3,0.5", {"sensor.max_rnage", "unknown key", "max_range"}},
      {"sensor.max_range=abc", {"sensor.max_range", "expected a number", "\"abc\""}},
      {"sensor.max_range=", {"--vary sensor.max_range=", "empty"}},
      {"sensor.max_range=0.3,,0.5", {"--vary sensor.max_range", "empty value"}},
      {"sensor.max_range=0.5,-1", {"sensor.max_range=-1 (cell 2 of 2)", "expected a number > 0"}},
      {"path.loops=1,1.5", {"path.loops=1.5 (cell 2 of 2)", "path.loops", "integer"}},
      {"sensor.max_range=0.3:0.5", {"--vary sensor.max_range=0.3:0.5", "start:stop:count"}},
      {"sensor.max_range=log:0:1:3", {"log range needs start and stop > 0"}},
      {"sensor.noise_std[2]=0.1", {"sensor.noise_std has 2 elements, no [2]"}},
      {"sensor.max_range[0]=0.1", {"sensor.max_range is not a list"}},
      {"bogus=1,2", {"bogus", "unknown key"}},
      {"sensor.max_range=0.3,0.3", {"0.3 is listed twice"}},
  };
  for (const Case& c : cases) {
    const fs::path out = dir_ / "never";
    const auto r = run_slamlab({"sweep", scenario_.string(), "--vary", c.vary, "--runs", "2",
                                "--out", out.string(), "--progress", "never"},
                               dir_);
    EXPECT_EQ(r.status, 2) << c.vary << ": " << r.err;
    for (const std::string& part : c.expected) {
      EXPECT_NE(r.err.find(part), std::string::npos)
          << c.vary << ": '" << r.err << "' lacks '" << part << "'";
    }
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.vary << ": one line: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.vary;
    EXPECT_TRUE(r.out.empty()) << c.vary;
  }
}

TEST_F(Sweep, CellsEqualMonteCarloOfTheScenarioEditedByHand) {
  ASSERT_EQ(run_slamlab({"sweep", scenario_.string(), "--vary", "sensor.max_range=0.35,0.6",
                         "--vary", "sensor.noise_std[0]=0.01,0.03", "--runs", "3", "--jobs", "2",
                         "--out", (dir_ / "s").string(), "--progress", "never"},
                        dir_)
                .status,
            0);
  const auto sweep = nlohmann::json::parse(read_file(dir_ / "s/sweep.json"));
  ASSERT_EQ(sweep["cells"].size(), 4u);
  // Cell 3 (0-based): max_range 0.6, noise_std[0] 0.03; the first key varies slowest.
  const auto& cell = sweep["cells"][3];
  EXPECT_EQ(cell["values"]["sensor.max_range"], 0.6);
  EXPECT_EQ(cell["values"]["sensor.noise_std[0]"], 0.03);
  std::string text = read_file(scenario_);
  text = std::regex_replace(text, std::regex("\"max_range\": 0.5"), "\"max_range\": 0.6");
  text = std::regex_replace(text, std::regex("\"noise_std\": \\[0.01, 0.01\\]"),
                            "\"noise_std\": [0.03, 0.01]");
  write_file(dir_ / "edited.json", text);
  ASSERT_EQ(run_slamlab({"montecarlo", (dir_ / "edited.json").string(), "--runs", "3", "--out",
                         (dir_ / "m").string(), "--progress", "never"},
                        dir_)
                .status,
            0);
  const auto mc = nlohmann::json::parse(read_file(dir_ / "m/montecarlo.json"));
  EXPECT_EQ(cell["filters"], mc["filters"]);
  // And the cells differ from each other (the values reached the simulation).
  EXPECT_NE(sweep["cells"][0]["filters"], cell["filters"]);
  // One CSV row per cell and estimator; a heat map per estimator and metric.
  const std::string csv = read_file(dir_ / "s/sweep.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 4 * 2);
  for (const char* f : {"ekf", "ukf"}) {
    for (const char* ext : {".png", ".svg", ".pdf"}) {
      EXPECT_TRUE(
          fs::exists(dir_ / "s/plots" / (std::string("heatmap_") + f + "_position_rmse_m" + ext)));
    }
  }
  const std::string html = read_file(dir_ / "s/sweep_report.html");
  EXPECT_EQ(html.find("http"), std::string::npos) << "the report must be self-contained";
  EXPECT_NE(html.find("data:image/svg+xml;base64,"), std::string::npos);
}

// One process and N shards merged, run in sibling folders with the same relative arguments.
void expect_shards_merge_to_one_process(const fs::path& dir, const std::string& command,
                                        const std::string& kind) {
  fs::create_directories(dir / "one");
  ASSERT_EQ(run_in(dir / "one", command + " --out out"), 0) << read_file(dir / "one/err.txt");
  const auto one = tree(dir / "one/out");
  ASSERT_FALSE(one.empty());
  for (int n : {1, 2, 3, 7}) {
    const fs::path d = dir / std::to_string(n);
    fs::create_directories(d);
    std::string parts;
    for (int k = 1; k <= n; ++k) {
      ASSERT_EQ(run_in(d, command + " --shard " + std::to_string(k) + "/" + std::to_string(n) +
                              " --out out"),
                0)
          << read_file(d / "err.txt");
      parts += " out/" + kind + "_part_" + std::to_string(k) + "_of_" + std::to_string(n) + ".json";
    }
    ASSERT_EQ(run_in(d, "merge" + parts + " --out out"), 0) << read_file(d / "err.txt");
    const auto merged = tree(d / "out");
    EXPECT_EQ(merged.size(), one.size()) << n << " shards";
    for (const auto& [name, bytes] : one) {
      const auto it = merged.find(name);
      ASSERT_NE(it, merged.end()) << name << " missing after merging " << n << " shards";
      EXPECT_TRUE(it->second == bytes) << name << " differs after merging " << n << " shards";
    }
  }
}

TEST_F(Sweep, MonteCarloShardsMergeToTheBytesOfOneProcess) {
  SKIP_UNDER_SANITIZERS();
  expect_shards_merge_to_one_process(
      dir_, "montecarlo '" + scenario_.string() + "' --runs 7 --progress never", "montecarlo");
}

TEST_F(Sweep, SweepShardsMergeToTheBytesOfOneProcess) {
  expect_shards_merge_to_one_process(dir_,
                                     "sweep '" + scenario_.string() +
                                         "' --vary sensor.max_range=0.35,0.6 --runs 4 "
                                         "--progress never",
                                     "sweep");
}

// The sweep report on A4 pages: fonts embedded, every cell's ANEES of sweep.json in the table
// (to the report's 4 significant digits), and the plots as vectors on their own pages.
TEST_F(Sweep, ReportPdfHoldsTheTableAndThePlots) {
  ASSERT_EQ(run_in(dir_, "sweep '" + scenario_.string() +
                             "' --vary sensor.max_range=0.35,0.6 --runs 3 --progress never "
                             "--out s"),
            0)
      << read_file(dir_ / "err.txt");
  const fs::path pdf = dir_ / "s/sweep_report.pdf";
  ASSERT_TRUE(fs::exists(pdf));
  const int pages = slamlab::testing::pdf_pages(pdf);
  ASSERT_GE(pages, 2);
  const std::string info = slamlab::testing::command_output("pdfinfo '" + pdf.string() + "'");
  EXPECT_NE(info.find("595.276 x 841.89 pts (A4)"), std::string::npos) << info;
  const auto fonts = slamlab::testing::pdf_fonts(pdf);
  ASSERT_FALSE(fonts.empty());
  for (const auto& f : fonts) EXPECT_TRUE(f.embedded) << f.name;
  const std::string text = slamlab::testing::pdf_text(pdf);
  const auto sweep = nlohmann::json::parse(read_file(dir_ / "s/sweep.json"));
  int checked = 0;
  for (const auto& cell : sweep["cells"]) {
    for (const auto& [name, f] : cell["filters"].items()) {
      ASSERT_TRUE(f["anees"].is_number()) << name;
      char anees[32];
      std::snprintf(anees, sizeof anees, "%.4g", f["anees"].get<double>());
      EXPECT_NE(text.find(anees), std::string::npos) << name << " ANEES " << anees;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 4);
  EXPECT_NE(text.find("sensor.max_range"), std::string::npos);
  // The plots are drawn as vectors: no raster image anywhere in the report.
  EXPECT_EQ(slamlab::testing::pdf_image_count(pdf, 1, pages), 0);
}

TEST_F(Sweep, MergeRefusesPartsThatDoNotBelongTogether) {
  const std::string mc = "montecarlo '" + scenario_.string() + "' --progress never ";
  ASSERT_EQ(run_in(dir_, mc + "--runs 5 --shard 1/3 --out p"), 0);
  ASSERT_EQ(run_in(dir_, mc + "--runs 5 --shard 3/3 --out p"), 0);
  ASSERT_EQ(run_in(dir_, mc + "--runs 5 --shard 2/4 --out q"), 0);
  ASSERT_EQ(run_in(dir_, mc + "--runs 6 --shard 2/3 --out r"), 0);
  ASSERT_EQ(run_in(dir_, mc + "--runs 5 --seed 9 --shard 2/3 --out s"), 0);
  // A part of another version of the program.
  auto part = nlohmann::json::parse(read_file(dir_ / "p/montecarlo_part_1_of_3.json"));
  part["version"] = "0.0.1";
  write_file(dir_ / "v/montecarlo_part_1_of_3.json", part.dump());
  write_file(dir_ / "junk.json", "{\"a\": 1}");
  struct Case {
    std::string parts, expected;
  };
  const std::vector<Case> cases = {
      {"p/montecarlo_part_1_of_3.json p/montecarlo_part_3_of_3.json", "missing shard 2 of 3"},
      {"p/montecarlo_part_1_of_3.json", "missing shards 2, 3 of 3"},
      {"p/montecarlo_part_1_of_3.json p/montecarlo_part_1_of_3.json p/montecarlo_part_3_of_3.json",
       "shard 1 of 3 is given twice"},
      {"p/montecarlo_part_1_of_3.json q/montecarlo_part_2_of_4.json", "one of 4 shards"},
      {"p/montecarlo_part_1_of_3.json r/montecarlo_part_2_of_3.json", "a part of other work"},
      {"p/montecarlo_part_1_of_3.json s/montecarlo_part_2_of_3.json", "a part of other work"},
      {"v/montecarlo_part_1_of_3.json p/montecarlo_part_3_of_3.json", "written by slamlab 0.0.1"},
      {"junk.json", "junk.json: not a slamlab part file"},
      {"nothing.json", "nothing.json: cannot read"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(run_in(dir_, "merge " + c.parts + " --out merged"), 2) << c.parts;
    const std::string err = read_file(dir_ / "err.txt");
    EXPECT_NE(err.find(c.expected), std::string::npos) << c.parts << ": " << err;
    EXPECT_FALSE(fs::exists(dir_ / "merged")) << c.parts;
  }
  // Bad --shard: exit 2 naming it, no part written.
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0"}) {
    EXPECT_EQ(run_in(dir_, mc + "--runs 5 --shard " + std::string(bad) + " --out bad"), 2) << bad;
    EXPECT_NE(read_file(dir_ / "err.txt").find("--shard"), std::string::npos) << bad;
    EXPECT_FALSE(fs::exists(dir_ / "bad")) << bad;
  }
}

TEST_F(Sweep, GnuParallelShardsMergeToTheBytesOfOneProcess) {
  SKIP_UNDER_SANITIZERS();
  if (std::system("command -v parallel >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "GNU parallel is not installed (Debian package parallel)";
  }
  const std::string sweep = "sweep '" + scenario_.string() +
                            "' --vary sensor.noise_std[1]=log:0.005:0.04:3 --runs 3 "
                            "--progress never";
  fs::create_directories(dir_ / "one");
  ASSERT_EQ(run_in(dir_ / "one", sweep + " --out out"), 0);
  fs::create_directories(dir_ / "par");
  // The README's one-liner, shards as separate processes.
  const std::string command = "cd '" + (dir_ / "par").string() +
                              "' && parallel --will-cite --halt now,fail=1 -j 2 '" SLAMLAB_EXE
                              "' " +
                              sweep + " --shard {}/4 --out out ::: 1 2 3 4 >/dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  ASSERT_EQ(run_in(dir_ / "par", "merge out/sweep_part_*_of_4.json --out out"), 0)
      << read_file(dir_ / "par/err.txt");
  EXPECT_EQ(tree(dir_ / "par/out"), tree(dir_ / "one/out"));
}

}  // namespace
