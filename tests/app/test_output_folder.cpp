// The output folder through the real executable: a run killed (SIGKILL) at several points
// leaves the folder as the previous run wrote it or as the new run finished it, never a mix,
// and no temporaries in it; an --out or --save-log that cannot be written stops the command
// (exit status 1) before any work.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "support/cli.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using slamlab::testing::read_file;
using slamlab::testing::run_slamlab;

const std::string kScenario = std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/seed-localization.json";

class OutputFolder : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = slamlab::testing::fresh_test_dir("slamlab_out_folder_"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Every file of a folder, relative to it.
std::set<std::string> files_of(const fs::path& folder) {
  std::set<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(folder))
    if (!e.is_directory()) files.insert(fs::relative(e.path(), folder).string());
  return files;
}

// A folder's files and their bytes; the measured runtimes (in metrics.json, run.json and
// the reports, the only bytes that differ between two runs of one seed) left out.
std::map<std::string, std::string> contents_of(const fs::path& folder) {
  std::map<std::string, std::string> contents;
  const std::regex runtime("\"runtime_us_per_step\": ?[-+.0-9eE]*");
  for (const std::string& f : files_of(folder)) {
    if (f == "report.html" || f == "report.pdf") {
      contents[f] = "";
    } else if (f == "metrics.json" || f == "run.json") {
      contents[f] = std::regex_replace(read_file(folder / f), runtime, "");
    } else {
      contents[f] = read_file(folder / f);
    }
  }
  return contents;
}

std::vector<std::string> run_args(const std::string& seed, const fs::path& out) {
  return {"run", kScenario, "--filters", "ekf",        "--every", "30",    "--seed",
          seed,  "--jobs",  "1",         "--progress", "never",   "--out", out.string()};
}

// The number of files in the staging folder of process `pid` beside `out` (none before it
// starts writing, and again once it has been renamed into place).
std::size_t staged_files(const fs::path& out, pid_t pid) {
  std::size_t n = 0;
  std::error_code ec;
  const fs::path staging =
      out.parent_path() / ("." + out.filename().string() + ".staging-" + std::to_string(pid));
  for (fs::recursive_directory_iterator f(staging, ec), end; !ec && f != end; f.increment(ec))
    if (!f->is_directory(ec)) ++n;
  return n;
}

// Starts slamlab with args and kills it with SIGKILL as soon as its staging folder beside
// `out` holds at least `files` files (or when it has ended by itself); waits for it. Kill
// points follow the run's progress, not a clock, so a loaded machine moves none of them past
// the end of the run.
void run_and_kill(const std::vector<std::string>& args, const fs::path& out, std::size_t files) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(SLAMLAB_EXE)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execv(SLAMLAB_EXE, argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (staged_files(out, pid) >= files) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

TEST_F(OutputFolder, AKilledRunLeavesTheOldResultsOrTheNewWhole) {
  // The two complete results: seed 1 (the folder's first content) and seed 2.
  ASSERT_EQ(run_slamlab(run_args("2", dir_ / "reference2"), dir_).status, 0);
  ASSERT_EQ(run_slamlab(run_args("1", dir_ / "out"), dir_).status, 0);
  const std::map<std::string, std::string> run1 = contents_of(dir_ / "out");
  const std::map<std::string, std::string> run2 = contents_of(dir_ / "reference2");
  const std::string trajectory1 = run1.at("trajectory.csv");
  const std::string trajectory2 = run2.at("trajectory.csv");
  ASSERT_NE(trajectory1, trajectory2);
  ASSERT_TRUE(run1.count("report.html") && run1.count("run.json") && run1.count("figures/ekf.png"));
  ASSERT_GT(run1.size(), 8u);

  // Killed once the staging folder exists, after the results, while drawing frames, and
  // with all but the last file written.
  int replaced = 0;
  for (const std::size_t files :
       {std::size_t{0}, std::size_t{3}, run1.size() / 2, run1.size() - 1}) {
    run_and_kill(run_args("2", dir_ / "out"), dir_ / "out", files == 0 ? 1 : files);
    const std::map<std::string, std::string> now = contents_of(dir_ / "out");
    EXPECT_TRUE(now == run1 || now == run2)
        << "killed with " << files << " files staged, the folder holds files of two runs";
    if (now == run2) {
      ++replaced;
      ASSERT_EQ(run_slamlab(run_args("1", dir_ / "out"), dir_).status, 0);
    }
  }
  EXPECT_LT(replaced, 4) << "no kill came before the end of the run";
  // A finished command removes the staging folders the killed ones left beside the folder.
  ASSERT_EQ(run_slamlab(run_args("2", dir_ / "out"), dir_).status, 0);
  EXPECT_EQ(read_file(dir_ / "out/trajectory.csv"), trajectory2);
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".out.staging-"), std::string::npos) << e.path();
}

// Not bad input but a folder that stops the work: exit status 1 (spec/cli.md), one message.
TEST_F(OutputFolder, AnOutThatCannotBeWrittenStopsWithStatus1BeforeTheRun) {
  const fs::path file = dir_ / "a-file";
  std::ofstream(file) << "x";
  for (const fs::path& out : {file, file / "below"}) {
    const auto r = run_slamlab(run_args("1", out), dir_);
    EXPECT_EQ(r.status, 1) << out;
    EXPECT_EQ(r.err.rfind("slamlab: " + out.string() + ": cannot write the results there", 0), 0u)
        << r.err;
    EXPECT_EQ(r.out, "") << "the run started before the output folder was checked";
  }
  EXPECT_EQ(read_file(file), "x");
  // --out itself bad (no folder named) stays a usage error.
  EXPECT_EQ(run_slamlab(run_args("1", "/"), dir_).status, 2);
}

TEST_F(OutputFolder, ALogThatCannotBeWrittenStopsWithStatus1BeforeTheRun) {
  const fs::path file = dir_ / "a-file";
  std::ofstream(file) << "x";
  for (const fs::path& log : {dir_ / "a-folder", file / "run.log"}) {
    fs::create_directories(dir_ / "a-folder");
    std::vector<std::string> args = run_args("1", dir_ / "out");
    args.insert(args.end(), {"--save-log", log.string()});
    const auto r = run_slamlab(args, dir_);
    EXPECT_EQ(r.status, 1) << log;
    EXPECT_EQ(r.err.rfind("slamlab: --save-log " + log.string() + ": cannot write", 0), 0u)
        << r.err;
    EXPECT_EQ(r.out, "") << "the run started before the log's place was checked";
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
  EXPECT_EQ(read_file(file), "x");
  EXPECT_TRUE(fs::is_empty(dir_ / "a-folder"));
}

TEST_F(OutputFolder, RenderRedrawsTheFolderAndKeepsItsResults) {
  ASSERT_EQ(run_slamlab(run_args("1", dir_ / "out"), dir_).status, 0);
  const std::string metrics = read_file(dir_ / "out/metrics.json");
  const std::set<std::string> files = files_of(dir_ / "out");
  const auto r =
      run_slamlab({"render", (dir_ / "out").string(), "--no-frames", "--progress", "never"}, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_file(dir_ / "out/metrics.json"), metrics);
  const std::set<std::string> redrawn = files_of(dir_ / "out");
  // Without frames: the results, the figures and the report; the frames and animations of
  // the earlier drawing are gone with it.
  EXPECT_TRUE(redrawn.count("run.json") && redrawn.count("report.html") &&
              redrawn.count("trajectory.csv"));
  for (const std::string& f : redrawn) {
    EXPECT_TRUE(files.count(f)) << f;
    EXPECT_EQ(f.rfind("frames/", 0), std::string::npos) << f;
    EXPECT_EQ(f.find("animation"), std::string::npos) << f;
  }
}

}  // namespace
