#include "render/montecarlo_report.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/atomic_file.hpp"
#include "record/number_text.hpp"
#include "render/pdf_document.hpp"
#include "render/plots.hpp"
#include "render/report.hpp"
#include "render/report_assets.hpp"
#include "render/report_pdf.hpp"
#include "render/surfaces.hpp"

namespace slamlab::render {

namespace {

namespace fs = std::filesystem;
const std::string kDash = "\u2014";

std::string result(double v) { return format_significant(v, kResultDigits); }
std::string result(const std::optional<double>& v) { return v ? result(*v) : kDash; }
std::string spread(const Spread& s) { return result(s.mean) + " \u00b1 " + result(s.std); }
std::string range(const Spread& s) { return result(s.min) + " \u2013 " + result(s.max); }

// The tables of the report as text, shared by the HTML and the PDF.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

Table rmse_table(const MonteCarloReportInput& in) {
  Table t;
  t.header = {"estimator",
              "runs used",
              "diverged",
              "position RMSE [m]",
              "range",
              "heading RMSE [rad]",
              "final position error [m]"};
  const bool slam = in.mode == "slam";
  if (slam) t.header.push_back("landmark RMSE [m]");
  for (const MonteCarloFilterSummary& s : in.filters) {
    std::vector<std::string> row = {s.name,
                                    std::to_string(s.runs),
                                    std::to_string(s.diverged),
                                    spread(s.position_rmse_m),
                                    range(s.position_rmse_m),
                                    spread(s.heading_rmse_rad),
                                    spread(s.final_position_error_m)};
    if (slam) row.push_back(s.landmark_rmse_m ? spread(*s.landmark_rmse_m) : kDash);
    t.rows.push_back(row);
  }
  return t;
}

Table consistency_table(const MonteCarloReportInput& in) {
  Table t;
  t.header = {"estimator", "ANEES (expect 3)", "95% band",   "ANEES in band", "steps in band",
              "ANIS",      "ANIS band",        "NIS in band"};
  for (const MonteCarloFilterSummary& s : in.filters) {
    const std::optional<ChiSquareBand> anis_band = s.nis.anis_band();
    t.rows.push_back(
        {s.name, result(s.anees), result(s.band.lower) + " \u2013 " + result(s.band.upper),
         s.anees ? (s.band.contains(*s.anees) ? "yes" : "no") : kDash, result(s.steps_in_band),
         result(s.nis.anis()),
         anis_band ? result(anis_band->lower) + " \u2013 " + result(anis_band->upper) : kDash,
         result(s.nis.in_95_band())});
  }
  return t;
}

// The N-run average NEES of each estimator against time, with the 95% band of an average
// of as many runs as that step had (it narrows where runs are left out, after divergences).
PlotPage nees_over_time(const MonteCarloReportInput& in) {
  PlotPage page;
  page.title = in.scenario + " \u2014 average pose NEES over " + std::to_string(in.runs) + " runs";
  PlotSpec spec;
  spec.x_label = in.dt_s > 0 ? "time [s]" : "step";
  spec.y_label = "average NEES (3 dof)";
  spec.log_y = true;
  spec.note = "95% band of the N-run average, log scale";
  double lo = 1e300, hi = 0.0;
  for (std::size_t j = 0; j < in.filters.size(); ++j) {
    const MonteCarloFilterSummary& s = in.filters[j];
    const Rgba colour = filter_colour(s.name, static_cast<int>(j));
    Series band, line;
    band.kind = Series::Kind::kBand;
    band.colour = j == 0 ? colours::kBand : colour;
    band.label = j == 0 ? "95% band" : "";
    line.label = s.name + " average NEES";
    line.colour = colour;
    line.line_width_px = 1.3;
    line.dash_px = series_dash(static_cast<int>(j));
    for (std::size_t k = 0; k < s.nees_by_step.size() && k < s.runs_by_step.size(); ++k) {
      const double x = in.dt_s > 0 ? static_cast<double>(k) * in.dt_s : static_cast<double>(k);
      const double v = s.runs_by_step[k] > 0 ? s.nees_by_step[k] : std::nan("");
      line.x.push_back(x);
      line.y.push_back(v);
      if (j == 0 && s.runs_by_step[k] > 0) {
        const ChiSquareBand b = chi_square_band(3, s.runs_by_step[k]);
        band.x.push_back(x);
        band.y_lo.push_back(b.lower);
        band.y_hi.push_back(b.upper);
        lo = std::min(lo, b.lower);
        hi = std::max(hi, b.upper);
      }
      if (std::isfinite(v) && v > 0) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    if (j == 0) spec.series.push_back(band);
    spec.series.push_back(line);
  }
  Series expected;
  expected.label = "expected value 3";
  expected.colour = Rgba::hex(0x757575);
  expected.dashed = true;
  expected.line_width_px = 1.0;
  if (!spec.series.empty() && !spec.series.back().x.empty()) {
    expected.x = {spec.series.back().x.front(), spec.series.back().x.back()};
    expected.y = {3.0, 3.0};
    spec.series.push_back(expected);
  }
  if (hi > 0) {
    spec.y_min = std::max(lo, 1e-3);
    spec.y_max = hi;
  }
  page.panels.push_back(spec);
  return page;
}

std::string html_table(const Table& t, const std::string& css_class) {
  std::string out = "<table class=\"" + css_class + "\"><thead><tr>";
  for (std::size_t c = 0; c < t.header.size(); ++c)
    out += std::string(c ? "<th class=\"n\">" : "<th>") + html_escape(t.header[c]) + "</th>";
  out += "</tr></thead><tbody>\n";
  for (const auto& row : t.rows) {
    out += "<tr>";
    for (std::size_t c = 0; c < row.size(); ++c)
      out += std::string(c ? "<td class=\"n\">" : "<th>") + html_escape(row[c]) +
             (c ? "</td>" : "</th>");
    out += "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

PdfTable pdf_table(const Table& t, double font_pt) {
  PdfTable p;
  p.header = t.header;
  p.rows = t.rows;
  p.align.assign(t.header.size(), PdfTable::Align::kRight);
  p.align[0] = PdfTable::Align::kLeft;
  p.first_column_bold = true;
  p.font_pt = font_pt;
  return p;
}

std::vector<std::pair<std::string, std::string>> what_was_run(const MonteCarloReportInput& in) {
  return {{"scenario", in.scenario},
          {"problem", in.mode},
          {"runs", std::to_string(in.runs)},
          {"seeds", std::to_string(in.first_seed) + " to " +
                        std::to_string(in.first_seed +
                                       static_cast<std::uint64_t>(in.runs > 0 ? in.runs - 1 : 0))},
          {"slamlab version", in.version},
          {"command line", in.command_line}};
}

const char* kExplanation =
    "Each run simulates the scenario with its own seed and runs every estimator on the same "
    "noise draws. RMSE columns give the mean \u00b1 the sample standard deviation over the runs "
    "that did not diverge (range: lowest to highest). ANEES is the pose NEES averaged over runs "
    "and steps; a consistent estimator lies in the 95% band. Steps in band: share of steps "
    "whose N-run average NEES lies in the band for that many runs.";

}  // namespace

bool write_montecarlo_report(const MonteCarloReportInput& in, const std::string& out_dir,
                             std::string* error) {
  const fs::path out(out_dir), figures = out / "figures";
  std::error_code ec;
  fs::create_directories(figures, ec);
  if (ec) {
    if (error) *error = "cannot create directory " + figures.string() + ": " + ec.message();
    return false;
  }
  const Table rmse = rmse_table(in), consistency = consistency_table(in);
  const PlotPage nees = nees_over_time(in);
  const DrawFunction draw_nees = [&nees](cairo_t* cr, double w, double h) {
    draw_page(cr, nees, w, h);
  };
  const std::string stem = (figures / "montecarlo_nees").string();
  if (!save_png(draw_nees, 1200, 560, stem + ".png", error) ||
      !save_svg(draw_nees, 1200, 560, stem + ".svg", error) ||
      !save_pdf(draw_nees, 1200, 560, stem + ".pdf", error)) {
    return false;
  }
  std::string divergences;
  for (const MonteCarloFilterSummary& s : in.filters) {
    if (s.diverged > 0)
      divergences += s.name + " diverged in " + std::to_string(s.diverged) + " of " +
                     std::to_string(s.runs + s.diverged) + " runs (left out of the statistics). ";
  }

  // HTML.
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
          "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src "
          "data:; style-src 'unsafe-inline'\">\n"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
       << "<title>slamlab Monte Carlo report: " << html_escape(in.scenario) << "</title>\n<style>"
       << report_assets::kStyle << "</style></head><body>\n";
  html << "<h1>" << html_escape(in.scenario) << " <span class=\"muted\" "
       << "style=\"font-weight:normal\">(Monte Carlo, " << in.runs << " runs)</span></h1>\n";
  if (!in.description.empty()) html << "<p>" << html_escape(in.description) << "</p>\n";
  if (!divergences.empty())
    html << "<div class=\"alert diverged\">" << html_escape(divergences) << "</div>\n";
  html << "<h2 class=\"first\">What was run</h2>\n<table class=\"kv run\">\n";
  for (const auto& [k, v] : what_was_run(in))
    html << "<tr><th>" << html_escape(k) << "</th><td>" << html_escape(v) << "</td></tr>\n";
  html << "</table>\n<p class=\"muted\">" << html_escape(kExplanation) << " Results to "
       << kResultDigits << " significant digits; montecarlo.json holds the full values.</p>\n";
  html << "<h2>Errors</h2>\n" << html_table(rmse, "montecarlo-rmse");
  html << "<h2>Consistency</h2>\n" << html_table(consistency, "montecarlo-consistency");
  const std::string caption =
      "Average pose NEES against time with its 95% band (figures/montecarlo_nees.png, .svg, .pdf; "
      "data in montecarlo_nees.csv)";
  std::ifstream svg_in(stem + ".svg", std::ios::binary);
  std::ostringstream svg;
  svg << svg_in.rdbuf();
  html << "<figure class=\"plot\"><img alt=\"" << html_escape(caption)
       << "\" src=\"data:image/svg+xml;base64," << base64(svg.str()) << "\"><figcaption>"
       << html_escape(caption) << "</figcaption></figure>\n";
  html << "<p class=\"muted\" style=\"margin-top:40px\">Made by slamlab " << html_escape(in.version)
       << ".</p>\n</body></html>\n";
  if (!write_file_atomically((out / "montecarlo_report.html").string(), html.str(), error))
    return false;

  // PDF.
  PdfDocument doc("slamlab Monte Carlo report: " + in.scenario);
  doc.heading(in.scenario + " (Monte Carlo, " + std::to_string(in.runs) + " runs)", 1);
  if (!in.description.empty()) doc.paragraph(in.description);
  if (!divergences.empty()) doc.alert(divergences);
  doc.heading("What was run", 2);
  PdfTable run;
  run.header = {"item", "value"};
  run.first_column_bold = true;
  for (const auto& [k, v] : what_was_run(in)) run.rows.push_back({k, v});
  doc.table(run);
  doc.paragraph(std::string(kExplanation) + " Results to " + std::to_string(kResultDigits) +
                    " significant digits; montecarlo.json holds the full values.",
                true);
  doc.heading("Errors", 2);
  doc.table(pdf_table(rmse, 7.5));
  doc.heading("Consistency", 2);
  doc.table(pdf_table(consistency, 7.5));
  doc.figure(draw_nees, 900, 420, caption + ".");
  std::string reason;
  const std::string pdf = doc.finish(&reason);
  if (pdf.empty()) {
    if (error) *error = "cannot write " + (out / "montecarlo_report.pdf").string() + ": " + reason;
    return false;
  }
  return write_file_atomically((out / "montecarlo_report.pdf").string(), pdf, error);
}

}  // namespace slamlab::render
