// The Monte Carlo report through the executable: montecarlo_report.html and .pdf and the
// NEES plot, the same bytes from two processes, fonts embedded, the numbers of
// montecarlo.json at the stated digits, and the HTML page loading in headless Chromium
// with its plot decoded and no error.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/cli.hpp"
#include "support/pdf_tools.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace slamlab::testing;

const std::string kScenarios = std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/";
const char* kReportFiles[] = {"montecarlo_report.html", "montecarlo_report.pdf",
                              "figures/montecarlo_nees.png", "figures/montecarlo_nees.svg",
                              "figures/montecarlo_nees.pdf"};

std::string significant4(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%#.4g", v);
  std::string s = text;
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

class MonteCarloReport : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = fresh_test_dir("slamlab_mc_report_"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  fs::path run(const std::string& name, const std::string& jobs) {
    const fs::path out = dir_ / name;
    const Result r =
        run_slamlab({"montecarlo", kScenarios + "seed-localization.json", "--runs", "6", "--jobs",
                     jobs, "--progress", "never", "--out", out.string()},
                    dir_);
    EXPECT_EQ(r.status, 0) << r.err;
    return out;
  }
};

TEST_F(MonteCarloReport, SameBytesFontsAndNumbers) {
  // The same command twice (the report shows the command line), the first result moved away.
  const fs::path b = dir_ / "b";
  fs::rename(run("a", "2"), b);
  const fs::path a = run("a", "2");
  for (const char* f : kReportFiles) {
    ASSERT_TRUE(fs::exists(a / f)) << f;
    EXPECT_EQ(read_file(a / f), read_file(b / f)) << f << " differs between two processes";
  }
  const fs::path pdf = a / "montecarlo_report.pdf";
  for (const PdfFont& font : pdf_fonts(pdf)) EXPECT_TRUE(font.embedded) << font.name;
  EXPECT_FALSE(pdf_fonts(pdf).empty());
  EXPECT_GE(pdf_pages(pdf), 1);

  const nlohmann::json j = nlohmann::json::parse(read_file(a / "montecarlo.json"));
  const std::string text = pdf_text(pdf);
  const std::string html = read_file(a / "montecarlo_report.html");
  for (const auto& [name, f] : j.at("filters").items()) {
    const std::string anees = significant4(f.at("anees").get<double>());
    const std::string mean = significant4(f.at("position_rmse_m").at("mean").get<double>());
    const std::string spread = significant4(f.at("position_rmse_m").at("std").get<double>());
    for (const std::string* report : {&text, &html}) {
      EXPECT_NE(report->find(anees), std::string::npos) << name << " ANEES " << anees;
      EXPECT_NE(report->find(mean + " \u00b1"), std::string::npos) << name << " RMSE " << mean;
      EXPECT_NE(report->find(spread), std::string::npos) << name << " RMSE spread " << spread;
    }
    EXPECT_NE(html.find(mean + " \u00b1 " + spread), std::string::npos);
  }
}

TEST_F(MonteCarloReport, HtmlLoadsInChromium) {
  const char* chromium = "/usr/bin/chromium";
  if (access(chromium, X_OK) != 0) GTEST_SKIP() << chromium << " is missing";
  const fs::path out = run("c", "2");
  std::string html = read_file(out / "montecarlo_report.html");
  const std::string probe = R"JS(<script>
window.__errors = [];
window.addEventListener('error', function (e) { __errors.push(String(e.message || 'load error')); }, true);
window.addEventListener('load', function () {
  var images = Array.from(document.images);
  var bad = images.filter(function (i) { return !(i.complete && i.naturalWidth > 0); }).length;
  var rows = document.querySelectorAll('table.montecarlo-rmse tbody tr').length;
  var pre = document.createElement('pre');
  pre.textContent = 'PROBE' + JSON.stringify({images: images.length, bad: bad, rows: rows,
      errors: __errors, width: document.documentElement.scrollWidth}) + 'EBORP';
  document.body.appendChild(pre);
});
</script>)JS";
  html.insert(html.find("<head>") + 6, probe);
  fs::create_directories(dir_ / "probe");
  std::ofstream(dir_ / "probe" / "page.html", std::ios::binary) << html;
  const std::string command =
      std::string(chromium) +
      " --headless --no-sandbox --disable-gpu --disable-background-networking --no-first-run "
      "--disable-sync --window-size=1265,900 --virtual-time-budget=10000 --user-data-dir=" +
      (dir_ / "profile").string() + " --dump-dom file://" +
      (dir_ / "probe" / "page.html").string() + " 2>/dev/null";
  std::string dom;
  for (int attempt = 0; attempt < 2 && dom.find("}EBORP") == std::string::npos; ++attempt)
    dom = command_output(command);
  const std::size_t from = dom.find("PROBE{"), to = dom.find("}EBORP") + 1;
  ASSERT_NE(from, std::string::npos) << dom.substr(0, 400);
  ASSERT_GT(to, from);
  std::string found = dom.substr(from + 5, to - from - 5);
  for (std::size_t at; (at = found.find("&quot;")) != std::string::npos;)
    found.replace(at, 6, "\"");
  const nlohmann::json probe_result = nlohmann::json::parse(found);
  EXPECT_EQ(probe_result.at("images").get<int>(), 1);
  EXPECT_EQ(probe_result.at("bad").get<int>(), 0);
  EXPECT_EQ(probe_result.at("rows").get<int>(), 2);  // ekf, ukf
  EXPECT_TRUE(probe_result.at("errors").empty()) << probe_result.dump();
  EXPECT_LE(probe_result.at("width").get<int>(), 1265);  // fits the window
}

}  // namespace
