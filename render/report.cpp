#include "render/report.hpp"
#include "core/estimator_registry.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "record/number_text.hpp"
#include "render/report_assets.hpp"
#include "render/report_pdf.hpp"
#include "render/style.hpp"

namespace slamlab::render {

std::string base64(const std::string& bytes) {
  static const char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

const FilterMetrics* find_metrics(const std::vector<FilterMetrics>& metrics,
                                  const std::string& name) {
  for (const FilterMetrics& m : metrics) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

namespace {

// A right-aligned number cell; data-value keeps the full double so a test (or a reader's
// script) can compare with metrics.json exactly.
std::string num(double value, int decimals) {
  if (!std::isfinite(value)) return "<td class=\"n\">\u2014</td>";
  char shown[64], exact[64];
  std::snprintf(shown, sizeof shown, "%.*f", decimals, value);
  std::snprintf(exact, sizeof exact, "%.17g", value);
  return std::string("<td class=\"n\" data-value=\"") + exact + "\">" + shown + "</td>";
}
// A result: kResultDigits significant digits shown, the full double in data-value.
std::string result(double value) {
  if (!std::isfinite(value)) return "<td class=\"n\">\u2014</td>";
  char exact[64];
  std::snprintf(exact, sizeof exact, "%.17g", value);
  return std::string("<td class=\"n\" data-value=\"") + exact + "\">" +
         format_significant(value, kResultDigits) + "</td>";
}
std::string result(const std::optional<double>& value) {
  return value ? result(*value) : "<td class=\"n\">\u2014</td>";
}
std::string integer(long value) {
  return "<td class=\"n\" data-value=\"" + std::to_string(value) + "\">" + std::to_string(value) +
         "</td>";
}
std::string empty_cell() { return "<td class=\"n\">\u2014</td>"; }
std::string band(const std::optional<ChiSquareBand>& b) {
  if (!b) return empty_cell();
  return "<td class=\"n\">" + format_significant(b->lower, kResultDigits) + " \u2013 " +
         format_significant(b->upper, kResultDigits) + "</td>";
}

std::string image_tag(const ReportImage& image, const std::string& css_class) {
  std::string uri;
  if (!image.svg.empty())
    uri = "data:image/svg+xml;base64," + base64(image.svg);
  else if (!image.png.empty())
    uri = "data:image/png;base64," + base64(image.png);
  else
    return {};
  return "<figure class=\"" + css_class + "\"><img alt=\"" + html_escape(image.caption) +
         "\" src=\"" + uri + "\"><figcaption>" + html_escape(image.caption) +
         "</figcaption></figure>\n";
}

void landmark_table(std::ostringstream& out, const RunRecord& record, const FilterMetrics* m) {
  const bool slam = record.problem == Problem::kSlam;
  if (!m) {
    out << "<p class=\"muted\">No metrics for this filter.</p>\n";
    return;
  }
  if (!slam) {
    out << "<h3>Known map</h3><p class=\"muted\">Localization: the landmark positions were given "
           "to the "
           "estimator, which does not estimate them; the table lists the known map and how often "
           "each "
           "landmark was observed.</p>\n";
    out << "<table class=\"landmarks\" data-filter=\"" << html_escape(m->name)
        << "\"><thead><tr><th class=\"n\">id</th>"
           "<th class=\"n\">x [m]</th><th class=\"n\">y [m]</th><th "
           "class=\"n\">observations</th></tr></thead><tbody>\n";
    for (const LandmarkError& l : m->landmarks) {
      out << "<tr>" << integer(l.id) << num(l.true_x_m, 3) << num(l.true_y_m, 3)
          << integer(l.observations) << "</tr>\n";
    }
    out << "</tbody></table>\n";
    return;
  }
  out << "<h3>Landmarks: true against estimated</h3>\n";
  out << "<table class=\"landmarks\" data-filter=\"" << html_escape(m->name)
      << "\"><thead><tr><th class=\"n\">id</th>"
         "<th class=\"n\">true x [m]</th><th class=\"n\">true y [m]</th><th class=\"n\">est. x "
         "[m]</th>"
         "<th class=\"n\">est. y [m]</th><th class=\"n\">error [m]</th><th class=\"n\">std x "
         "[m]</th>"
         "<th class=\"n\">std y [m]</th><th class=\"n\">observations</th></tr></thead><tbody>\n";
  for (const LandmarkError& l : m->landmarks) {
    out << "<tr>" << integer(l.id) << num(l.true_x_m, 3) << num(l.true_y_m, 3);
    if (l.mapped) {
      out << num(l.est_x_m, 3) << num(l.est_y_m, 3) << num(l.error_m, 4) << num(l.std_x_m, 4)
          << num(l.std_y_m, 4);
    } else {
      out << empty_cell() << empty_cell() << empty_cell() << empty_cell() << empty_cell();
    }
    out << integer(l.observations) << "</tr>\n";
  }
  out << "</tbody></table>\n";
}

// What each estimator made of the sightings, against the simulation's truth. Shown
// when at least one filter's outcomes could be counted.
void association_table(std::ostringstream& out, const RunRecord& record,
                       const std::vector<FilterMetrics>& metrics) {
  bool any = false;
  for (const FilterMetrics& m : metrics) any = any || m.association.has_value();
  if (!any) return;
  out << "<h2>Data association</h2>\n<p class=\"muted\">Every sighting of the steps a filter ran, "
         "against where it really came from: <b>correct</b> used as its own landmark, <b>wrong</b> "
         "used as another, <b>missed</b> a real sighting left out, <b>new landmarks</b> the first "
         "estimate of a landmark, <b>false new</b> a landmark started from clutter or a second "
         "estimate of one already mapped, <b>clutter</b> false sightings left out or used.";
  // SLAM: what the final map holds that stands for no true landmark, and what was pruned.
  const bool slam = record.problem == Problem::kSlam;
  if (slam) {
    out << " <b>spurious</b> estimates in the final map standing for no true landmark, "
           "<b>pruned</b> estimates removed for want of sightings, by where their first sighting "
           "came from.";
  }
  // Tentative landmarks (sensor.confirm_sightings): what the list before the state did.
  bool tentative = false;
  for (const FilterMetrics& m : metrics) {
    tentative = tentative || (m.association && m.association->provisional);
  }
  if (tentative) {
    out << " <b>tentative</b> sightings of landmarks not yet confirmed, and the tentative "
           "landmarks "
           "they made: <b>started</b>, <b>confirmed</b> (entered the map), <b>expired</b>, each "
           "with those founded on clutter in brackets; <b>entry delay</b> the steps from the first "
           "sighting of a real landmark to its entry (mean, max).";
  }
  out << "</p>\n";
  out << "<table class=\"association\"><thead><tr><th>filter</th><th>method</th>"
         "<th class=\"n\">sightings</th><th class=\"n\">correct</th><th class=\"n\">wrong</th>"
         "<th class=\"n\">missed</th><th class=\"n\">new landmarks</th><th class=\"n\">false "
         "new</th>"
         "<th class=\"n\">clutter rejected</th><th class=\"n\">clutter accepted</th>";
  if (slam) {
    out << "<th class=\"n\">spurious</th><th class=\"n\">pruned clutter</th>"
           "<th class=\"n\">pruned real</th>";
  }
  if (tentative) {
    out << "<th class=\"n\">tentative</th><th class=\"n\">started</th>"
           "<th class=\"n\">confirmed</th><th class=\"n\">expired</th>"
           "<th class=\"n\">entry delay</th>";
  }
  out << "</tr></thead><tbody>\n";
  for (std::size_t i = 0; i < record.filters.size(); ++i) {
    const FilterMetrics* m = find_metrics(metrics, record.filters[i].name);
    if (!m) continue;
    out << "<tr data-filter=\"" << html_escape(m->name)
        << "\"><th><span class=\"swatch\" style=\"background:"
        << filter_colour(m->name, static_cast<int>(i)).css() << "\"></span>" << html_escape(m->name)
        << "</th><td>"
        << html_escape(m->association_method.empty() ? "\u2014" : m->association_method) << "</td>";
    if (const auto& a = m->association) {
      out << integer(a->sightings) << integer(a->correct) << integer(a->wrong) << integer(a->missed)
          << integer(a->new_landmarks) << integer(a->false_new_landmarks())
          << integer(a->clutter_rejected) << integer(a->clutter_accepted());
      if (slam)
        out << integer(a->spurious_landmarks) << integer(a->pruned_clutter)
            << integer(a->pruned_real());
    } else {
      for (int c = 0; c < (slam ? 11 : 8); ++c) out << empty_cell();
    }
    if (tentative) {
      const auto& a = m->association;
      if (a && a->provisional) {
        const AssociationOutcomes::Provisional& h = *a->provisional;
        const auto with_clutter = [](int all, int clutter) {
          return "<td class=\"n\">" + std::to_string(all) + " (" + std::to_string(clutter) +
                 ")</td>";
        };
        char delay[64];
        std::snprintf(delay, sizeof delay, "%.1f, %d", h.entry_delay_steps_mean,
                      h.entry_delay_steps_max);
        out << integer(a->tentative + a->clutter_tentative)
            << with_clutter(h.started, h.started_clutter)
            << with_clutter(h.confirmed, h.confirmed_clutter)
            << with_clutter(h.expired, h.expired_clutter) << "<td class=\"n\">" << delay << "</td>";
      } else {
        for (int c = 0; c < 5; ++c) out << empty_cell();
      }
    }
    out << "</tr>\n";
  }
  out << "</tbody></table>\n";
}

struct MetricRow {
  const char* label;
  std::string (*cell)(const FilterMetrics&);
};

const MetricRow kMetricRows[] = {
    {"status",
     [](const FilterMetrics& m) {
       return std::string("<td class=\"n\"><span class=\"") +
              (m.status == TrackStatus::kOk ? "ok" : "bad") + "\">" +
              html_escape(track_status_name(m.status)) + "</span></td>";
     }},
    {"position RMSE [m]", [](const FilterMetrics& m) { return result(m.position_rmse_m); }},
    {"heading RMSE [rad]", [](const FilterMetrics& m) { return result(m.heading_rmse_rad); }},
    {"final position error [m]",
     [](const FilterMetrics& m) { return result(m.final_position_error_m); }},
    {"landmark RMSE [m]", [](const FilterMetrics& m) { return result(m.landmark_rmse_m); }},
    {"landmarks mapped", [](const FilterMetrics& m) { return integer(m.landmarks_mapped); }},
    {"ANEES (3 dof, expect 3)", [](const FilterMetrics& m) { return result(m.anees); }},
    {"NEES in 95% band", [](const FilterMetrics& m) { return result(m.nees_in_95_band); }},
    {"ANEES 95% band, steps as if independent",
     [](const FilterMetrics& m) { return band(m.anees_band); }},
    {"steps with NEES undefined",
     [](const FilterMetrics& m) { return integer(m.nees_undefined_steps); }},
    {"ANIS (NIS per update step)", [](const FilterMetrics& m) { return result(m.nis.anis()); }},
    {"ANIS expected (mean dof)",
     [](const FilterMetrics& m) { return result(m.nis.anis_expected()); }},
    {"ANIS 95% band", [](const FilterMetrics& m) { return band(m.nis.anis_band()); }},
    {"NIS in 95% band", [](const FilterMetrics& m) { return result(m.nis.in_95_band()); }},
    {"runtime [\u00b5s/step]",
     [](const FilterMetrics& m) { return result(m.runtime_us_per_step); }},
};

void player(std::ostringstream& out, const std::vector<std::string>& frames_png,
            const std::vector<int>& steps, const std::vector<double>& times_s,
            const std::string& name, double fps) {
  if (frames_png.empty()) return;
  out << "<div class=\"player\" data-fps=\"" << fps << "\" data-steps=\"";
  for (std::size_t i = 0; i < steps.size(); ++i) out << (i ? " " : "") << steps[i];
  out << "\" data-times=\"";
  char t[32];
  for (std::size_t i = 0; i < times_s.size(); ++i) {
    std::snprintf(t, sizeof t, "%.2f", times_s[i]);
    out << (i ? " " : "") << t;
  }
  out << "\"><img class=\"view\" alt=\"animation of " << html_escape(name) << "\">\n";
  out << "<div class=\"controls\"><button class=\"play\" type=\"button\">\u25b6 play</button>"
         "<button class=\"pause\" type=\"button\">\u275a\u275a pause</button>"
         "<button class=\"prev\" type=\"button\">\u25c0 step</button><button class=\"next\" "
         "type=\"button\">step \u25b6</button>"
         "<input type=\"range\" min=\"0\" value=\"0\" aria-label=\"frame\"><span class=\"label "
         "muted\"></span></div>\n";
  // Frames in a <template>: parsed but not rendered, each decoded when shown.
  out << "<template class=\"frames\">";
  for (const std::string& png : frames_png)
    out << "<img src=\"data:image/png;base64," << base64(png) << "\">";
  out << "</template></div>\n";
}

// The 3-D view of one filter: what it shows, the final figure, the player and the video.
void view3d_section(std::ostringstream& out, const ReportView3d& view3d, const ReportView* f,
                    const std::string& name, bool frames_drawn) {
  out << "<h3>3-D view</h3>\n";
  if (!view3d.unavailable.empty()) {
    out << "<p class=\"bad view3d-missing\">The 3-D view was requested but could not be drawn: "
        << html_escape(view3d.unavailable) << "</p>\n";
    return;
  }
  char scale[64];
  std::snprintf(scale, sizeof scale, "%g", view3d.heading_scale_m_per_rad);
  out << "<p class=\"muted\">Perspective view ("
      << html_escape(view3d.camera == "follow" ? "camera following the robot" : "fixed camera")
      << "): landmarks as pillars, the estimated map as discs with their ellipses on the floor, "
         "and the pose "
         "covariance as an ellipsoid in (x, y, heading) above the estimated robot, heading drawn "
         "upwards at "
      << scale
      << " m per radian. The black dot is the true pose in the same space: a tilted ellipsoid "
         "shows "
         "heading error coupled with position error.</p>\n";
  if (f == nullptr) return;
  if (!f->figure.png.empty()) out << image_tag(f->figure, "figure view3d");
  if (!frames_drawn) return;
  player(out, f->player_frames_png, f->player_steps, f->player_times_s, name + " (3-D)", 10.0);
  if (!f->video_mp4.empty()) {
    out << "<video class=\"animation view3d\" controls muted preload=\"auto\" "
           "src=\"data:video/mp4;base64,"
        << base64(f->video_mp4) << "\"></video>\n";
  }
  if (!f->video_note.empty())
    out << "<p class=\"muted\">" << html_escape(f->video_note) << "</p>\n";
}

}  // namespace

std::string report_html(const ReportInput& input) {
  const RunRecord& record = *input.record;
  const std::vector<FilterMetrics>& metrics = *input.metrics;
  std::ostringstream out;
  out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
         // No request can leave the page: only inline styles and scripts, data: media.
         "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src "
         "data:; "
         "media-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      << "<title>slamlab report: " << html_escape(display_title(record)) << "</title>\n<style>"
      << report_assets::kStyle << "</style></head><body>\n";
  out << "<h1>" << html_escape(display_title(record))
      << " <span class=\"muted\" style=\"font-weight:normal\">("
      << html_escape(problem_name(record.problem)) << ")</span></h1>\n";
  if (!record.description.empty()) out << "<p>" << html_escape(record.description) << "</p>\n";

  for (const FilterTrack& track : record.filters) {
    const FilterMetrics* m = find_metrics(metrics, track.name);
    const TrackStatus status = m ? m->status : track.status;
    if (status == TrackStatus::kOk) continue;
    const std::string reason = m ? m->reason : track.reason;
    const int step = m ? m->diverged_step : track.diverged_step;
    out << "<div class=\"alert diverged\">" << html_escape(track.name) << ": "
        << html_escape(track_status_name(status)) << " at step " << step
        << (reason.empty() ? "" : " \u2014 " + html_escape(reason)) << "</div>\n";
  }

  out << "<h2 class=\"first\">What was run</h2>\n<table class=\"kv run\">\n";
  auto kv = [&](const std::string& k, const std::string& v) {
    out << "<tr><th>" << html_escape(k) << "</th><td>" << v << "</td></tr>\n";
  };
  kv("scenario", html_escape(record.scenario_name));
  kv("problem", html_escape(problem_name(record.problem)));
  kv("date", html_escape(input.date_text));
  kv("slamlab version", html_escape(input.version));
  kv("seed", std::to_string(record.seed));
  {
    char line[128];
    std::snprintf(line, sizeof line, "%d steps of %g s (%.2f s)", record.step_count(), record.dt_s,
                  record.t_s.empty() ? 0.0 : record.t_s.back() - record.t_s.front());
    kv("steps", line);
  }
  std::string names;
  for (const FilterTrack& t : record.filters) names += (names.empty() ? "" : ", ") + t.name;
  kv("estimators", html_escape(names));
  kv("command line", "<code>" + html_escape(record.command_line) + "</code>");
  kv("ellipses", html_escape(std::to_string(static_cast<int>(std::lround(input.ellipse_sigma)))) +
                     "&sigma;" +
                     (std::abs(input.ellipse_magnification - 1) > 1e-12
                          ? " <span class=\"bad\">magnified &times;" +
                                html_escape(std::to_string(input.ellipse_magnification)) + "</span>"
                          : ""));
  out << "</table>\n";
  for (const std::string& note : input.notes)
    out << "<p class=\"muted\">Note: " << html_escape(note) << "</p>\n";

  if (!record.parameters.empty()) {
    out << "<h3>Input parameters</h3>\n<table class=\"kv parameters\">\n";
    for (const auto& [label, value] : record.parameters) {
      out << "<tr><th>" << html_escape(label) << "</th><td><code>" << html_escape(value)
          << "</code></td></tr>\n";
    }
    out << "</table>\n";
  }

  if (record.filters.size() > 1) {
    out << "<h2>Comparison</h2>\n<table class=\"comparison\"><thead><tr><th></th>";
    for (std::size_t i = 0; i < record.filters.size(); ++i) {
      out << "<th class=\"n\"><span class=\"swatch\" style=\"background:"
          << filter_colour(record.filters[i].name, static_cast<int>(i)).css() << "\"></span>"
          << html_escape(record.filters[i].name) << "</th>";
    }
    out << "</tr></thead><tbody>\n";
    for (const MetricRow& row : kMetricRows) {
      out << "<tr><th>" << row.label << "</th>";
      for (const FilterTrack& t : record.filters) {
        const FilterMetrics* m = find_metrics(metrics, t.name);
        out << (m ? row.cell(*m) : empty_cell());
      }
      out << "</tr>\n";
    }
    out << "</tbody></table>\n";
    for (const ReportImage& image : input.comparison) out << image_tag(image, "comparison");
  }

  association_table(out, record, metrics);

  for (std::size_t i = 0; i < record.filters.size(); ++i) {
    const FilterTrack& track = record.filters[i];
    const FilterMetrics* m = find_metrics(metrics, track.name);
    const ReportFilter* rf = i < input.filters.size() ? &input.filters[i] : nullptr;
    const ReportView* f = rf ? &rf->view(ViewKind::k2d) : nullptr;
    out << "<h2 id=\"filter-" << html_escape(track.name)
        << "\"><span class=\"swatch\" style=\"background:"
        << filter_colour(track.name, static_cast<int>(i)).css() << "\"></span>"
        << html_escape(track.name) << "</h2>\n";
    if (m && m->status != TrackStatus::kOk) {
      out << "<div class=\"alert diverged\">" << html_escape(track_status_name(m->status))
          << " at step " << m->diverged_step
          << (m->reason.empty() ? "" : ": " + html_escape(m->reason)) << "</div>\n";
    }
    if (m) {
      out << "<table class=\"metrics\" data-filter=\"" << html_escape(track.name) << "\"><tbody>\n";
      for (const MetricRow& row : kMetricRows)
        out << "<tr><th>" << row.label << "</th>" << row.cell(*m) << "</tr>\n";
      out << "</tbody></table>\n";
    }
    landmark_table(out, record, m);
    if (!f) continue;
    if (!f->figure.svg.empty() || !f->figure.png.empty()) out << image_tag(f->figure, "figure");
    for (const ReportImage& plot : rf->plots) out << image_tag(plot, "plot");
    out << "<h3>Animation</h3>\n";
    if (!input.frames_drawn) {
      out << "<p class=\"muted\">Frames were not drawn for this run (--no-frames).</p>\n";
    }
    player(out, f->player_frames_png, f->player_steps, f->player_times_s, track.name, 10.0);
    if (!f->video_mp4.empty()) {
      out << "<video class=\"animation\" controls muted preload=\"auto\" "
             "src=\"data:video/mp4;base64,"
          << base64(f->video_mp4) << "\"></video>\n";
    }
    if (!f->video_note.empty())
      out << "<p class=\"muted\">" << html_escape(f->video_note) << "</p>\n";
    if (input.view3d.requested) {
      view3d_section(out, input.view3d, &rf->view(ViewKind::k3d), track.name, input.frames_drawn);
    }
  }
  out << "<p class=\"muted\" style=\"margin-top:40px\">Made by slamlab "
      << html_escape(input.version) << ". Results are shown to " << kResultDigits
      << " significant digits, landmark positions to 1 mm and their errors to 0.1 mm; the full "
         "numbers are those of metrics.json and landmarks.csv beside this file.</p>\n";
  out << "<script>" << report_assets::kPlayerScript << "</script>\n</body></html>\n";
  return out.str();
}

}  // namespace slamlab::render
