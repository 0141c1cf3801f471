// render_run twice on the same run gives the same files with the same bytes: frames of both
// views, figures (PNG, SVG, PDF) and plots. The report differs only where it says the date
// (its embedded pictures are the files compared).
// Cairo numbers SVG surfaces with a counter over the whole process, so within one test the
// second SVG has other "surfaceN" ids; they are masked (one run per process, as slamlab
// makes, gives the same SVG bytes).

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>

#include "render/fake_run.hpp"
#include "render/render.hpp"
#include "support/pdf_tools.hpp"

namespace slamlab::render {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Every file under dir by its relative path, with its bytes.
std::map<std::string, std::string> files_under(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = slurp(e.path());
  }
  return files;
}

// The text with every "base64,..." payload left out (std::regex recurses per character and
// overflows the stack on megabytes).
std::string without_data(const std::string& text) {
  std::string out;
  const std::string mark = "base64,";
  std::size_t from = 0;
  for (std::size_t at = text.find(mark); at != std::string::npos; at = text.find(mark, from)) {
    out.append(text, from, at + mark.size() - from);
    from = text.find_first_of("\"'<)", at);
    if (from == std::string::npos) from = text.size();
  }
  out.append(text, from, std::string::npos);
  return out;
}

std::map<std::string, std::string> render_into(const std::string& name, const std::string& date) {
  const RunRecord record =
      fake::fake_run(fake::FakeRunOptions{81, Problem::kSlam, {"ekf", "ukf"}, 4.0});
  const std::vector<FilterMetrics> metrics = fake::fake_metrics(record);
  const fs::path out =
      fs::temp_directory_path() / ("slamlab_same_bytes_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(out);
  RenderOptions options;
  options.width_px = 480;
  options.height_px = 270;
  options.every_steps = 20;
  options.jobs = 2;
  options.ffmpeg_path = "none";
  options.date_text = date;
  options.view3d = true;
  const RenderResult result = render_run(record, metrics, options, out.string());
  EXPECT_TRUE(result.ok) << result.error;
  std::map<std::string, std::string> files = files_under(out);
  fs::remove_all(out);
  return files;
}

TEST(RenderRun, SameRunGivesTheSameFilesAndBytes) {
  const auto a = render_into("a", "2024-01-01 00:00 UTC");
  const auto b = render_into("b", "2025-06-30 12:34 UTC");
  ASSERT_EQ(a.size(), b.size());
  for (const char* expected :
       {"frames/ekf/frame_000001.png", "frames3d/ukf/frame_000005.png", "figures/ekf.png",
        "figures/ekf.svg", "figures/comparison.pdf", "figures/ukf_3d.png",
        "figures/nees_comparison.svg", "report.html"}) {
    EXPECT_EQ(a.count(expected), 1u) << expected;
  }
  for (const auto& [path, bytes] : a) {
    const auto other = b.find(path);
    ASSERT_NE(other, b.end()) << path;
    if (path == "report.html") {
      // Its SVGs are embedded as base64 (with those ids): the text around them is compared.
      std::string dated = bytes;
      const std::string from = "2024-01-01 00:00 UTC";
      ASSERT_NE(dated.find(from), std::string::npos);
      dated.replace(dated.find(from), from.size(), "2025-06-30 12:34 UTC");
      EXPECT_TRUE(without_data(dated) == without_data(other->second))
          << "report.html differs beyond its date";
    } else if (path == "report.pdf") {
      // It prints the date: its text is compared with the date replaced.
      const fs::path dir =
          fs::temp_directory_path() / ("slamlab_same_pdf_" + std::to_string(::getpid()));
      fs::create_directories(dir);
      std::ofstream(dir / "a.pdf", std::ios::binary) << bytes;
      std::ofstream(dir / "b.pdf", std::ios::binary) << other->second;
      std::string text_a = slamlab::testing::pdf_text(dir / "a.pdf");
      const std::string text_b = slamlab::testing::pdf_text(dir / "b.pdf");
      fs::remove_all(dir);
      const std::string from = "2024-01-01 00:00 UTC";
      ASSERT_NE(text_a.find(from), std::string::npos);
      text_a.replace(text_a.find(from), from.size(), "2025-06-30 12:34 UTC");
      EXPECT_EQ(text_a, text_b) << "report.pdf differs beyond its date";
    } else if (fs::path(path).extension() == ".svg") {
      const std::regex id("surface[0-9]+");
      EXPECT_TRUE(std::regex_replace(bytes, id, "surface") ==
                  std::regex_replace(other->second, id, "surface"))
          << path << " differs";
    } else {
      EXPECT_TRUE(bytes == other->second) << path << " differs";
    }
  }
}

}  // namespace
}  // namespace slamlab::render
