#include "render/report_pdf.hpp"

#include <cmath>
#include <cstdio>

#include "core/estimator_registry.hpp"
#include "record/number_text.hpp"
#include "render/draw_scene.hpp"
#include "render/pdf_document.hpp"
#include "render/plots.hpp"

namespace slamlab::render {

namespace {

constexpr PdfTable::Align kLeftAlign = PdfTable::Align::kLeft;
constexpr PdfTable::Align kRightAlign = PdfTable::Align::kRight;
const std::string kDash = "\u2014";

std::string result(double value) { return format_significant(value, kResultDigits); }
std::string result(const std::optional<double>& value) { return value ? result(*value) : kDash; }
std::string band_text(const std::optional<ChiSquareBand>& b) {
  return b ? result(b->lower) + " \u2013 " + result(b->upper) : kDash;
}

struct MetricText {
  const char* label;
  std::string (*text)(const FilterMetrics&);
};

// The rows of report.html's metric tables, as text.
const MetricText kMetricTexts[] = {
    {"status", [](const FilterMetrics& m) { return std::string(track_status_name(m.status)); }},
    {"position RMSE [m]", [](const FilterMetrics& m) { return result(m.position_rmse_m); }},
    {"heading RMSE [rad]", [](const FilterMetrics& m) { return result(m.heading_rmse_rad); }},
    {"final position error [m]",
     [](const FilterMetrics& m) { return result(m.final_position_error_m); }},
    {"landmark RMSE [m]", [](const FilterMetrics& m) { return result(m.landmark_rmse_m); }},
    {"landmarks mapped", [](const FilterMetrics& m) { return std::to_string(m.landmarks_mapped); }},
    {"ANEES (3 dof, expect 3)", [](const FilterMetrics& m) { return result(m.anees); }},
    {"NEES in 95% band", [](const FilterMetrics& m) { return result(m.nees_in_95_band); }},
    {"ANEES 95% band, steps as if independent",
     [](const FilterMetrics& m) { return band_text(m.anees_band); }},
    {"steps with NEES undefined",
     [](const FilterMetrics& m) { return std::to_string(m.nees_undefined_steps); }},
    {"ANIS (NIS per update step)", [](const FilterMetrics& m) { return result(m.nis.anis()); }},
    {"ANIS expected (mean dof)",
     [](const FilterMetrics& m) { return result(m.nis.anis_expected()); }},
    {"ANIS 95% band", [](const FilterMetrics& m) { return band_text(m.nis.anis_band()); }},
    {"NIS in 95% band", [](const FilterMetrics& m) { return result(m.nis.in_95_band()); }},
    {"runtime [\u00b5s/step]",
     [](const FilterMetrics& m) { return result(m.runtime_us_per_step); }},
};

void landmark_table(PdfDocument& doc, const RunRecord& record, const FilterMetrics& m) {
  const auto pos = [](double v) { return format_fixed(v, kLandmarkPositionDecimals); };
  const auto err = [](double v) { return format_fixed(v, kLandmarkErrorDecimals); };
  PdfTable t;
  if (record.problem != Problem::kSlam) {
    doc.heading("Known map", 3);
    doc.paragraph(
        "Localization: the landmark positions were given to the estimator, which does not "
        "estimate them; the table lists the known map and how often each landmark was observed.",
        true);
    t.header = {"id", "x [m]", "y [m]", "observations"};
    t.align = {kRightAlign, kRightAlign, kRightAlign, kRightAlign};
    for (const LandmarkError& l : m.landmarks) {
      t.rows.push_back(
          {std::to_string(l.id), pos(l.true_x_m), pos(l.true_y_m), std::to_string(l.observations)});
    }
    doc.table(t);
    return;
  }
  doc.heading("Landmarks: true against estimated", 3);
  doc.paragraph(
      "Positions in metres to 1 mm, error and standard deviations to 0.1 mm; the full "
      "values are in landmarks.csv. A landmark never mapped shows \u2014.",
      true);
  t.header = {"id",        "true x [m]", "true y [m]", "est. x [m]",  "est. y [m]",
              "error [m]", "std x [m]",  "std y [m]",  "observations"};
  t.align.assign(t.header.size(), kRightAlign);
  for (const LandmarkError& l : m.landmarks) {
    std::vector<std::string> row = {std::to_string(l.id), pos(l.true_x_m), pos(l.true_y_m)};
    if (l.mapped) {
      for (const std::string& cell :
           {pos(l.est_x_m), pos(l.est_y_m), err(l.error_m), err(l.std_x_m), err(l.std_y_m)})
        row.push_back(cell);
    } else {
      row.insert(row.end(), 5, kDash);
    }
    row.push_back(std::to_string(l.observations));
    t.rows.push_back(row);
  }
  doc.table(t);
}

// The plots of `filters` (indices into record.filters), as report.html shows them.
void plots(PdfDocument& doc, const RunRecord& record, const std::vector<FilterMetrics>& metrics,
           const std::vector<int>& filters) {
  std::vector<const FilterMetrics*> m;
  for (int f : filters)
    m.push_back(find_metrics(metrics, record.filters[static_cast<std::size_t>(f)].name));
  const std::string what = filters.size() > 1
                               ? "all filters"
                               : record.filters[static_cast<std::size_t>(filters[0])].name;
  // Drawn at 800 units wide: the plots' 14-unit text comes out at about 9 pt.
  auto plot = [&](const PlotPage& page, double height, const std::string& caption) {
    doc.figure([&page](cairo_t* cr, double w, double h) { draw_page(cr, page, w, h); }, 800.0,
               height, caption, 0.55);
  };
  if (record.has_truth && !record.true_pose.empty()) {
    plot(error_page(record, filters), 640.0,
         "Pose error of " + what + " against time, with the \u00b13\u03c3 envelope.");
  }
  plot(nees_page(record, filters, m), 380.0,
       "Pose NEES of " + what + " against time, with the 95% chi-square band for 3 dof.");
  if (has_nis(record, filters)) {
    plot(nis_page(record, filters), 380.0,
         "NIS per degree of freedom of " + what +
             " at each update step, with the 95% chi-square band of that step's dof.");
  }
  if (record.problem == Problem::kSlam) {
    plot(landmark_page(record, filters, m), 380.0,
         "Final landmark error of " + what + " against the time the landmark was first seen.");
  }
}

void final_figure(PdfDocument& doc, const RunRecord& record, const std::vector<int>& filters,
                  const SceneOptions& scene_options, double width, double height,
                  const std::string& caption) {
  const Scene scene = final_scene(record, filters, scene_options);
  doc.figure(
      [&scene](cairo_t* cr, double w, double h) {
        const FrameLayout layout = frame_layout(w, h);
        draw_scene(cr, scene, layout, frame_view(scene, layout));
      },
      width, height, caption);
}

void frame_strip(PdfDocument& doc, const ReportView& view) {
  const std::size_t n = view.player_frames_png.size();
  if (n == 0) return;
  // Evenly spread over the run, the first and the last included.
  std::vector<std::string> pngs, captions;
  const std::size_t shown = std::min<std::size_t>(n, kStripFrames);
  for (std::size_t k = 0; k < shown; ++k) {
    const std::size_t i = shown == 1 ? n - 1 : k * (n - 1) / (shown - 1);
    pngs.push_back(view.player_frames_png[i]);
    std::string caption;
    if (i < view.player_steps.size()) caption = "step " + std::to_string(view.player_steps[i]);
    if (i < view.player_times_s.size())
      caption += ", t = " + format_fixed(view.player_times_s[i], 1) + " s";
    captions.push_back(caption);
  }
  doc.heading("Frames", 3);
  doc.image_strip(pngs, captions, 3);
}

}  // namespace

std::string report_pdf(const ReportInput& input, const SceneOptions& scene_options,
                       double canvas_width, double canvas_height, std::string* error) {
  const RunRecord& record = *input.record;
  const std::vector<FilterMetrics>& metrics = *input.metrics;
  PdfDocument doc("slamlab report: " + display_title(record));

  doc.heading(display_title(record) + " (" + problem_name(record.problem) + ")", 1);
  if (!record.description.empty()) doc.paragraph(record.description);
  for (const FilterTrack& track : record.filters) {
    const FilterMetrics* m = find_metrics(metrics, track.name);
    const TrackStatus status = m ? m->status : track.status;
    if (status == TrackStatus::kOk) continue;
    const std::string reason = m ? m->reason : track.reason;
    const int step = m ? m->diverged_step : track.diverged_step;
    doc.alert(track.name + ": " + track_status_name(status) + " at step " + std::to_string(step) +
              (reason.empty() ? "" : " \u2014 " + reason));
  }

  doc.heading("What was run", 2);
  {
    PdfTable run;
    run.header = {"", ""};
    run.first_column_bold = true;
    std::string names;
    for (const FilterTrack& t : record.filters) names += (names.empty() ? "" : ", ") + t.name;
    const double span = record.t_s.empty() ? 0.0 : record.t_s.back() - record.t_s.front();
    std::string ellipses = format_double(input.ellipse_sigma) + "\u03c3";
    if (std::abs(input.ellipse_magnification - 1) > 1e-12)
      ellipses += ", magnified \u00d7" + format_double(input.ellipse_magnification);
    run.rows = {{"scenario", record.scenario_name},
                {"problem", problem_name(record.problem)},
                {"date", input.date_text},
                {"slamlab version", input.version},
                {"seed", std::to_string(record.seed)},
                {"steps", std::to_string(record.step_count()) + " steps of " +
                              format_double(record.dt_s) + " s (" + format_fixed(span, 2) + " s)"},
                {"estimators", names},
                {"command line", record.command_line},
                {"ellipses", ellipses}};
    run.header = {"item", "value"};
    doc.table(run);
  }
  for (const std::string& note : input.notes) doc.paragraph("Note: " + note, true);
  if (!record.parameters.empty()) {
    doc.heading("Input parameters", 3);
    PdfTable p;
    p.header = {"parameter", "value"};
    p.first_column_bold = true;
    for (const auto& [label, value] : record.parameters) p.rows.push_back({label, value});
    doc.table(p);
  }

  std::vector<int> all;
  for (std::size_t i = 0; i < record.filters.size(); ++i) all.push_back(static_cast<int>(i));
  if (record.filters.size() > 1) {
    doc.heading("Comparison", 2);
    doc.paragraph("Results to " + std::to_string(kResultDigits) +
                      " significant digits; metrics.json holds the full values.",
                  true);
    PdfTable c;
    c.header = {"metric"};
    for (const FilterTrack& t : record.filters) c.header.push_back(t.name);
    c.align.assign(c.header.size(), kRightAlign);
    c.align[0] = kLeftAlign;
    c.first_column_bold = true;
    for (const MetricText& row : kMetricTexts) {
      std::vector<std::string> cells = {row.label};
      for (const FilterTrack& t : record.filters) {
        const FilterMetrics* m = find_metrics(metrics, t.name);
        cells.push_back(m ? row.text(*m) : kDash);
      }
      c.rows.push_back(cells);
    }
    doc.table(c);
    final_figure(doc, record, all, scene_options, canvas_width, canvas_height,
                 "Final state of all filters over the same truth.");
    plots(doc, record, metrics, all);
  }

  for (std::size_t i = 0; i < record.filters.size(); ++i) {
    const FilterTrack& track = record.filters[i];
    const FilterMetrics* m = find_metrics(metrics, track.name);
    doc.new_page();
    doc.heading("Estimator " + track.name, 2);
    if (m && m->status != TrackStatus::kOk) {
      doc.alert(std::string(track_status_name(m->status)) + " at step " +
                std::to_string(m->diverged_step) + (m->reason.empty() ? "" : ": " + m->reason));
    }
    if (!m) {
      doc.paragraph("No metrics for this filter.", true);
      continue;
    }
    PdfTable t;
    t.header = {"metric", track.name};
    t.align = {kLeftAlign, kRightAlign};
    t.first_column_bold = true;
    for (const MetricText& row : kMetricTexts) t.rows.push_back({row.label, row.text(*m)});
    doc.table(t);
    landmark_table(doc, record, *m);
    final_figure(doc, record, {static_cast<int>(i)}, scene_options, canvas_width, canvas_height,
                 "Final state of " + track.name + ".");
    plots(doc, record, metrics, {static_cast<int>(i)});
    if (i < input.filters.size()) frame_strip(doc, input.filters[i].view(ViewKind::k2d));
  }
  return doc.finish(error);
}

}  // namespace slamlab::render
