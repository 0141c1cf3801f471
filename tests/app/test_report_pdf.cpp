// report.pdf of a run through the real executable, read back by poppler: A4 pages, every
// font embedded, at most 2 MB, the landmark table of each filter with the numbers of
// landmarks.csv at the digits the report states, a vector final figure with ink across the
// page, the frame strip; --pdf-only and --no-pdf; the input table as the scenario wrote it.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/pdf_tools.hpp"
#include "support/sanitizers.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace slamlab::testing;

const std::string kScenarios = std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/";

std::vector<std::string> split(const std::string& line, char by) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, by);) cells.push_back(cell);
  return cells;
}
std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}
// The digits the report states: positions to 1 mm, errors and deviations to 0.1 mm.
std::string fixed(const std::string& value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, std::stod(value));
  std::string s = text;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

class ReportPdf : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = fresh_test_dir("slamlab_report_pdf_"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ReportPdf, SeedSlamPagesFontsLandmarkRowsAndFigure) {
#if defined(SLAMLAB_UNDER_ASAN)
  GTEST_SKIP() << "a whole run with frames and animation: normal build only (the PDF builder's "
                  "tests and the --pdf-only run cover the same code under the sanitizers)";
#endif
  const fs::path out = dir_ / "out";
  const Result r = run_slamlab({"run", kScenarios + "seed-slam.json", "--every", "30", "--progress",
                                "never", "--out", out.string()},
                               dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path pdf = out / "report.pdf";
  ASSERT_TRUE(fs::exists(pdf));
  ASSERT_TRUE(fs::exists(out / "report.html"));
  EXPECT_LE(fs::file_size(pdf), 2u * 1024 * 1024);

  const int pages = pdf_pages(pdf);
  ASSERT_GE(pages, 5);  // run and comparison, then each filter's pages
  const std::string info =
      command_output("pdfinfo -f 1 -l " + std::to_string(pages) + " " + quoted(pdf));
  std::size_t a4 = 0;
  for (std::size_t at = 0; (at = info.find("(A4)", at)) != std::string::npos; ++at) ++a4;
  EXPECT_EQ(a4, static_cast<std::size_t>(pages)) << info;
  const std::vector<PdfFont> fonts = pdf_fonts(pdf);
  ASSERT_FALSE(fonts.empty());
  for (const PdfFont& f : fonts) EXPECT_TRUE(f.embedded) << f.name;

  // Each filter's section holds a row per landmark of landmarks.csv, cell for cell.
  const std::string text = pdf_text(pdf);
  const std::size_t ekf_at = text.find("Estimator ekf"), ukf_at = text.find("Estimator ukf");
  ASSERT_NE(ekf_at, std::string::npos);
  ASSERT_NE(ukf_at, std::string::npos);
  ASSERT_LT(ekf_at, ukf_at);
  std::istringstream csv(read_file(out / "landmarks.csv"));
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line, "filter,id,true_x,true_y,est_x,est_y,error_m,std_x,std_y,observations");
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> c = split(line, ',');
    ASSERT_EQ(c.size(), 10u) << line;
    const std::vector<std::string> expected = {c[1],           fixed(c[2], 3), fixed(c[3], 3),
                                               fixed(c[4], 3), fixed(c[5], 3), fixed(c[6], 4),
                                               fixed(c[7], 4), fixed(c[8], 4), c[9]};
    const std::string section =
        c[0] == "ekf" ? text.substr(ekf_at, ukf_at - ekf_at) : text.substr(ukf_at);
    bool found = false;
    std::istringstream lines(section);
    for (std::string shown; std::getline(lines, shown) && !found;) found = words(shown) == expected;
    EXPECT_TRUE(found) << c[0] << " landmark " << c[1] << ": no row reading " << expected[0] << " "
                       << expected[1] << " ... " << expected[8];
    ++rows;
  }
  EXPECT_EQ(rows, 12);  // 6 landmarks, 2 filters

  // The page of ekf's final figure: drawn as vectors (no raster image), ink across the page.
  int figure_page = 0;
  for (int p = 1; p <= pages && figure_page == 0; ++p) {
    if (pdf_text(pdf, p, p).find("Final state of ekf.") != std::string::npos) figure_page = p;
  }
  ASSERT_GT(figure_page, 0);
  EXPECT_EQ(pdf_image_count(pdf, figure_page, figure_page), 0);
  const GreyPage grey = pdf_page_grey(pdf, figure_page, 40);
  ASSERT_GT(grey.width, 0);
  long dark = 0;
  int left = grey.width, right = 0;
  for (int y = 0; y < grey.height; ++y) {
    for (int x = 0; x < grey.width; ++x) {
      if (grey.at(x, y) >= 160) continue;
      ++dark;
      left = std::min(left, x);
      right = std::max(right, x);
    }
  }
  EXPECT_GT(dark, static_cast<long>(grey.pixels.size()) / 200);  // not blank
  EXPECT_GT(right - left, grey.width * 7 / 10);
  // The strip: six frames per filter, as raster images.
  EXPECT_EQ(pdf_image_count(pdf, 1, pages), 12);

  // The inputs as written: standard deviations squared, not 1e-04.
  for (const std::string& report : {text, read_file(out / "report.html")}) {
    EXPECT_NE(report.find("diag(0.01^2, 0.01^2)"), std::string::npos);
    EXPECT_NE(report.find("diag(0.005^2, 0.01^2)"), std::string::npos);
    EXPECT_EQ(report.find("1e-04"), std::string::npos);
    EXPECT_NE(report.find("4: (1.25, 0.8)"), std::string::npos);
  }
}

// A variance of 0.05 squared is 0.0025000000000000005 in binary: the report shows 0.05^2.
TEST_F(ReportPdf, InputsReadAsWrittenPdfOnlyAndNoPdf) {
  std::string scenario = read_file(kScenarios + "seed-localization.json");
  const std::string from = "\"noise_std\": [";
  const std::size_t at = scenario.find(from);
  ASSERT_NE(at, std::string::npos);
  scenario.replace(at, scenario.find(']', at) - at, from + "0.05, 0.8");
  const fs::path edited = dir_ / "noisy.json";
  std::ofstream(edited) << scenario;

  const fs::path pdf_only = dir_ / "pdf_only", no_pdf = dir_ / "no_pdf";
  Result r = run_slamlab({"run", edited.string(), "--no-frames", "--pdf-only", "--progress",
                          "never", "--out", pdf_only.string()},
                         dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(pdf_only / "report.pdf"));
  EXPECT_FALSE(fs::exists(pdf_only / "report.html"));
  EXPECT_TRUE(fs::exists(pdf_only / "metrics.json"));
  const std::string text = pdf_text(pdf_only / "report.pdf");
  EXPECT_NE(text.find("diag(0.05^2, 0.8^2)"), std::string::npos);
  EXPECT_EQ(text.find("0.0025000000000000005"), std::string::npos);
  EXPECT_EQ(text.find("0.6400000000000001"), std::string::npos);

  r = run_slamlab({"run", edited.string(), "--no-frames", "--no-pdf", "--progress", "never",
                   "--out", no_pdf.string()},
                  dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(no_pdf / "report.html"));
  EXPECT_FALSE(fs::exists(no_pdf / "report.pdf"));
  EXPECT_NE(read_file(no_pdf / "report.html").find("diag(0.05^2, 0.8^2)"), std::string::npos);

  // Both at once: refused, nothing written.
  const fs::path both = dir_ / "both";
  r = run_slamlab(
      {"run", edited.string(), "--no-frames", "--no-pdf", "--pdf-only", "--out", both.string()},
      dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--pdf-only"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(both));
}

}  // namespace
