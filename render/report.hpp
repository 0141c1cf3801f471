#pragma once

// The self-contained HTML report: every image and video inside as a data URI, no network.

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "metrics/metrics.hpp"
#include "record/run_record.hpp"
#include "render/scene.hpp"

namespace slamlab::render {

struct ReportImage {
  std::string caption;
  std::string svg;  // SVG text (embedded base64 in an <img>: Cairo glyph ids clash inline)
  std::string png;  // PNG bytes, used when svg is empty
};

// What the report shows of one view (2-D or 3-D) of one estimator.
struct ReportView {
  ReportImage figure;
  std::vector<std::string> player_frames_png;  // PNG bytes per player frame
  std::vector<int> player_steps;
  std::vector<double> player_times_s;
  std::string video_mp4;   // bytes; empty when not embedded
  std::string video_note;  // what happened to the video, shown under the player
};

struct ReportFilter {
  std::vector<ReportImage> plots;
  std::array<ReportView, kViewKinds> views;  // indexed by ViewKind
  ReportView& view(ViewKind kind) { return views[static_cast<std::size_t>(kind)]; }
  const ReportView& view(ViewKind kind) const { return views[static_cast<std::size_t>(kind)]; }
};

// The report's 3-D sections as a whole.
struct ReportView3d {
  bool requested = false;   // false: the report has no 3-D sections at all
  std::string unavailable;  // non-empty: why the 3-D view is missing (OpenGL failed)
  std::string camera;       // "fixed" or "follow"
  double heading_scale_m_per_rad = 0.0;
};

struct ReportInput {
  const RunRecord* record = nullptr;
  const std::vector<FilterMetrics>* metrics = nullptr;
  std::vector<ReportFilter> filters;    // parallel to record->filters
  std::vector<ReportImage> comparison;  // comparison figure and plots (several filters)
  std::string date_text;
  std::string version;
  double ellipse_sigma = 3.0;
  double ellipse_magnification = 1.0;
  bool frames_drawn = true;
  std::vector<std::string> notes;
  ReportView3d view3d;
};

std::string base64(const std::string& bytes);
std::string html_escape(const std::string& text);
// The metrics of the filter with this name, or nullptr.
const FilterMetrics* find_metrics(const std::vector<FilterMetrics>& metrics,
                                  const std::string& name);

// The whole report; a 3-D section per estimator after its animation when view3d.requested.
std::string report_html(const ReportInput& input);

}  // namespace slamlab::render
