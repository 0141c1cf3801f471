// The report's "Data association" table shows what pruning did, in SLAM only, with
// the numbers of the metrics.
#include <gtest/gtest.h>

#include <string>

#include "fake_run.hpp"
#include "render/report.hpp"

namespace slamlab {
namespace {

std::string report_of(const RunRecord& record, const std::vector<FilterMetrics>& metrics) {
  render::ReportInput in;
  in.record = &record;
  in.metrics = &metrics;
  in.filters.resize(record.filters.size());
  return render::report_html(in);
}

// The association table's part of the page.
std::string association_table(const std::string& html) {
  const std::size_t start = html.find("<table class=\"association\"");
  if (start == std::string::npos) return "";
  return html.substr(start, html.find("</table>", start) - start);
}

std::vector<FilterMetrics> with_outcomes(const RunRecord& record, bool slam) {
  std::vector<FilterMetrics> metrics = fake::fake_metrics(record);
  for (std::size_t f = 0; f < metrics.size(); ++f) {
    AssociationOutcomes a;
    a.sightings = 500;
    a.slam = slam;
    a.spurious_landmarks = 40 + static_cast<int>(f);
    a.landmarks_pruned = 77;
    a.pruned_clutter = 70;
    metrics[f].association_method = "nearest";
    metrics[f].association = a;
  }
  return metrics;
}

TEST(ReportPruning, SlamTableShowsSpuriousAndPrunedCounts) {
  const RunRecord record = fake::fake_run();
  const std::string table = association_table(report_of(record, with_outcomes(record, true)));
  ASSERT_FALSE(table.empty());
  EXPECT_NE(table.find("<th class=\"n\">spurious</th><th class=\"n\">pruned clutter</th>"
                       "<th class=\"n\">pruned real</th>"),
            std::string::npos);
  // ekf then ukf: spurious 40 and 41, pruned 70 from clutter and 7 real.
  for (const char* cells : {"data-value=\"40\">40</td><td class=\"n\" data-value=\"70\">70</td>"
                            "<td class=\"n\" data-value=\"7\">7</td>",
                            "data-value=\"41\">41</td>"}) {
    EXPECT_NE(table.find(cells), std::string::npos) << cells;
  }
}

TEST(ReportPruning, LocalizationTableHasNoPruningColumns) {
  fake::FakeRunOptions o;
  o.problem = Problem::kLocalization;
  const RunRecord record = fake::fake_run(o);
  const std::string table = association_table(report_of(record, with_outcomes(record, false)));
  ASSERT_FALSE(table.empty());
  EXPECT_EQ(table.find("pruned"), std::string::npos);
  EXPECT_EQ(table.find("spurious"), std::string::npos);
}

}  // namespace
}  // namespace slamlab
