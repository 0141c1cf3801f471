// render_run end to end on a small synthetic run: the files it promises, no stale files,
// clear errors, and a report whose numbers are the metrics' numbers.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "render/animation.hpp"
#include "render/fake_run.hpp"
#include "render/render.hpp"

namespace slamlab::render {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("slamlab_render_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

RenderOptions quick_options() {
  RenderOptions o;
  o.width_px = 640;
  o.height_px = 360;
  o.every_steps = 20;
  o.jobs = 2;
  o.ffmpeg_path = "none";
  o.date_text = "2024-01-01 00:00 UTC";
  return o;
}

TEST(RenderRun, WritesFramesFiguresPlotsAndReport) {
  RunRecord record = fake::fake_run(fake::FakeRunOptions{101, Problem::kSlam, {"ekf", "ukf"}, 4.0});
  // An innovation for the ekf only: its NIS plot, and the comparison's, are drawn; the ukf,
  // standing for an estimator without one, gets none.
  FilterTrack& ekf = record.filters[0];
  ekf.nis.assign(ekf.mean.size(), 2.0);
  ekf.nis_dof.assign(ekf.mean.size(), 2);
  const std::vector<FilterMetrics> metrics = fake::fake_metrics(record);
  const fs::path out = fresh_dir("run");
  // A stale frame from an earlier, longer run must not survive (it would enter the video).
  fs::create_directories(out / "frames" / "ekf");
  std::ofstream(out / "frames" / "ekf" / "frame_000999.png") << "old";
  int progress_calls = 0;
  RenderOptions options = quick_options();
  options.progress = [&](const std::string&, int done, int total) {
    EXPECT_LE(done, total);
    ++progress_calls;
  };
  const RenderResult result = render_run(record, metrics, options, out.string());
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_GT(progress_calls, 10);
  for (const char* f : {"ekf", "ukf"}) {
    const fs::path frames = out / "frames" / f;
    EXPECT_TRUE(fs::exists(frames / "frame_000001.png"));
    EXPECT_TRUE(fs::exists(frames / "frame_000006.png"));  // steps 0, 20, ..., 100
    EXPECT_FALSE(fs::exists(frames / "frame_000007.png"));
    for (const char* ext : {".png", ".svg", ".pdf"})
      EXPECT_TRUE(fs::exists(out / "figures" / (std::string(f) + ext)));
    for (const char* plot : {"errors_", "nees_", "landmarks_"}) {
      EXPECT_TRUE(fs::exists(out / "figures" / (std::string(plot) + f + ".png")));
      EXPECT_TRUE(fs::exists(out / "figures" / (std::string(plot) + f + ".svg")));
    }
  }
  EXPECT_TRUE(fs::exists(out / "figures" / "nis_ekf.png"));
  EXPECT_TRUE(fs::exists(out / "figures" / "nis_ekf.svg"));
  EXPECT_FALSE(fs::exists(out / "figures" / "nis_ukf.png"));
  EXPECT_TRUE(fs::exists(out / "figures" / "nis_comparison.svg"));
  EXPECT_FALSE(fs::exists(out / "frames" / "ekf" / "frame_000999.png"));
  for (const char* ext : {".png", ".svg", ".pdf"})
    EXPECT_TRUE(fs::exists(out / "figures" / (std::string("comparison") + ext)));
  EXPECT_TRUE(fs::exists(out / "figures" / "errors_comparison.png"));
  EXPECT_TRUE(fs::exists(out / "figures" / "nees_comparison.svg"));
  EXPECT_TRUE(fs::exists(out / "figures" / "landmarks_comparison.png"));
  EXPECT_FALSE(fs::exists(out / "report.html.tmp"));
  const std::string html = slurp(out / "report.html");
  ASSERT_FALSE(html.empty());
  EXPECT_NE(html.find("(figures/nis_ekf.png)"), std::string::npos);
  EXPECT_EQ(html.find("(figures/nis_ukf.png)"), std::string::npos);
  // Without ffmpeg: a note, no video, frames still there.
  EXPECT_FALSE(result.notes.empty());
  EXPECT_EQ(html.find("<video"), std::string::npos);
  EXPECT_NE(html.find("ffmpeg"), std::string::npos);
  // Self-contained: nothing but data URIs as sources.
  // (std::regex would overflow its stack on megabytes of base64: scan by hand.)
  int sources = 0;
  for (const std::string attribute : {" src=\"", " href=\""}) {
    for (std::size_t at = html.find(attribute); at != std::string::npos;
         at = html.find(attribute, at + 1)) {
      ++sources;
      EXPECT_EQ(html.compare(at + attribute.size(), 5, "data:"), 0) << html.substr(at, 80);
    }
  }
  EXPECT_GT(sources, 10);
  // The numbers are the metrics' numbers (full precision in data-value).
  char exact[64];
  std::snprintf(exact, sizeof exact, "data-value=\"%.17g\"", metrics[1].position_rmse_m);
  EXPECT_NE(html.find(exact), std::string::npos);
  std::snprintf(exact, sizeof exact, "data-value=\"%.17g\"", metrics[0].landmarks[3].error_m);
  EXPECT_NE(html.find(exact), std::string::npos);
  EXPECT_NE(html.find("fake-square"), std::string::npos);
  EXPECT_NE(html.find(record.command_line), std::string::npos);
  EXPECT_NE(html.find("0.1.0"), std::string::npos);  // the project version
  fs::remove_all(out);
}

// The number of video frames ffprobe counts in a file, or -1.
int video_frames(const std::string& ffprobe, const fs::path& file) {
  const std::string command = ffprobe +
                              " -v error -count_frames -select_streams v:0 -show_entries "
                              "stream=nb_read_frames -of csv=p=0 '" +
                              file.string() + "'";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  int frames = -1;
  if (std::fscanf(pipe, "%d", &frames) != 1) frames = -1;
  pclose(pipe);
  return frames;
}

// With ffmpeg: one MP4 with every frame and one GIF at half the frame rate per filter,
// made while the other stages ran, embedded in the report, no temporary file left.
TEST(RenderRun, AnimationsHoldEveryFrame) {
  const std::string ffmpeg = find_executable("ffmpeg"), ffprobe = find_executable("ffprobe");
  if (ffmpeg.empty() || ffprobe.empty()) GTEST_SKIP() << "ffmpeg or ffprobe not installed";
  const RunRecord record =
      fake::fake_run(fake::FakeRunOptions{201, Problem::kSlam, {"ekf", "ukf"}, 4.0});
  const fs::path out = fresh_dir("animation");
  RenderOptions options = quick_options();
  options.ffmpeg_path = "";
  options.width_px = 321;  // odd: the MP4 pads to even
  options.height_px = 180;
  const RenderResult result = render_run(record, fake::fake_metrics(record), options, out.string());
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_TRUE(result.notes.empty()) << result.notes.front();
  for (const char* f : {"ekf", "ukf"}) {
    // Steps 0, 20, ..., 200: 11 frames; the GIF keeps 10 of the 20 frames a second.
    EXPECT_TRUE(fs::exists(out / "frames" / f / "frame_000011.png"));
    EXPECT_EQ(video_frames(ffprobe, out / ("animation_" + std::string(f) + ".mp4")), 11) << f;
    EXPECT_EQ(video_frames(ffprobe, out / ("animation_" + std::string(f) + ".gif")), 6) << f;
  }
  for (const fs::directory_entry& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
    EXPECT_EQ(name.find(".log"), std::string::npos) << name;
  }
  const std::string html = slurp(out / "report.html");
  EXPECT_NE(html.find("<video"), std::string::npos);
  fs::remove_all(out);
}

// An ffmpeg that fails: a note naming the files, no video, the rest of the run written.
TEST(RenderRun, FailingFfmpegIsANoteNotAFailure) {
  const std::string fails = find_executable("false");
  ASSERT_FALSE(fails.empty());
  const RunRecord record = fake::fake_run(fake::FakeRunOptions{61, Problem::kSlam, {"ekf"}, 4.0});
  const fs::path out = fresh_dir("ffmpeg_fails");
  RenderOptions options = quick_options();
  options.ffmpeg_path = fails;
  const RenderResult result = render_run(record, fake::fake_metrics(record), options, out.string());
  ASSERT_TRUE(result.ok) << result.error;
  ASSERT_EQ(result.notes.size(), 1u);
  EXPECT_NE(result.notes[0].find("ffmpeg failed on"), std::string::npos) << result.notes[0];
  EXPECT_NE(result.notes[0].find("animation_ekf.gif"), std::string::npos) << result.notes[0];
  EXPECT_FALSE(fs::exists(out / "animation_ekf.mp4"));
  EXPECT_FALSE(fs::exists(out / "animation_ekf.gif"));
  EXPECT_TRUE(fs::exists(out / "report.html"));
  for (const fs::directory_entry& entry : fs::directory_iterator(out))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos);
  fs::remove_all(out);
}

TEST(RenderRun, NoFramesStillWritesFiguresAndReport) {
  const RunRecord record =
      fake::fake_run(fake::FakeRunOptions{60, Problem::kLocalization, {"ekf"}, 4.0});
  const fs::path out = fresh_dir("noframes");
  RenderOptions options = quick_options();
  options.frames = false;
  const RenderResult result = render_run(record, fake::fake_metrics(record), options, out.string());
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_FALSE(fs::exists(out / "frames"));
  EXPECT_TRUE(fs::exists(out / "figures" / "ekf.pdf"));
  EXPECT_FALSE(fs::exists(out / "figures" / "comparison.png"));     // one filter only
  EXPECT_FALSE(fs::exists(out / "figures" / "landmarks_ekf.png"));  // localization
  const std::string html = slurp(out / "report.html");
  EXPECT_NE(html.find("Known map"), std::string::npos);
  EXPECT_NE(html.find("--no-frames"), std::string::npos);
  fs::remove_all(out);
}

TEST(RenderRun, DivergedFilterIsShownProminently) {
  RunRecord record = fake::fake_run(fake::FakeRunOptions{80, Problem::kSlam, {"ekf", "ukf"}, 4.0});
  record.filters[1].status = TrackStatus::kDiverged;
  record.filters[1].reason = "covariance not positive definite";
  record.filters[1].diverged_step = 50;
  record.filters[1].mean.resize(51);
  record.filters[1].pose_cov.resize(51);
  std::vector<FilterMetrics> metrics = fake::fake_metrics(
      fake::fake_run(fake::FakeRunOptions{80, Problem::kSlam, {"ekf", "ukf"}, 4.0}));
  metrics[1].status = TrackStatus::kDiverged;
  metrics[1].reason = record.filters[1].reason;
  metrics[1].diverged_step = 50;
  const fs::path out = fresh_dir("diverged");
  const RenderResult result = render_run(record, metrics, quick_options(), out.string());
  ASSERT_TRUE(result.ok) << result.error;
  const std::string html = slurp(out / "report.html");
  EXPECT_NE(html.find("class=\"alert diverged\">ukf: diverged at step 50"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "frames" / "ukf" / "frame_000004.png"));  // 0, 20, 40, 50
  EXPECT_FALSE(fs::exists(out / "frames" / "ukf" / "frame_000005.png"));
  fs::remove_all(out);
}

TEST(RenderRun, UnwritableOutputFolderIsAClearError) {
  const RunRecord record = fake::fake_run(fake::FakeRunOptions{30, Problem::kSlam, {"ekf"}, 4.0});
  const fs::path blocker = fresh_dir("blocker");
  std::ofstream(blocker) << "a file, not a folder";
  const RenderResult result =
      render_run(record, fake::fake_metrics(record), quick_options(), (blocker / "out").string());
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.error.find((blocker / "out").string()), std::string::npos) << result.error;
  fs::remove(blocker);
}

}  // namespace
}  // namespace slamlab::render
