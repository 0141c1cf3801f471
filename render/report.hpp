#pragma once

// The self-contained HTML report: every image and video inside as a data URI, no network.

#include <string>
#include <utility>
#include <vector>

#include "metrics/metrics.hpp"
#include "record/run_record.hpp"

namespace slamlab::render {

struct ReportImage {
  std::string caption;
  std::string svg;  // SVG text (embedded base64 in an <img>: Cairo glyph ids clash inline)
  std::string png;  // PNG bytes, used when svg is empty
};

struct ReportFilter {
  std::vector<ReportImage> plots;
  ReportImage figure;
  std::vector<std::string> player_frames_png;  // PNG bytes per player frame
  std::vector<int> player_steps;
  std::vector<double> player_times_s;
  std::string video_mp4;   // bytes; empty when not embedded
  std::string video_note;  // what happened to the video, shown under the player
};

struct ReportInput {
  const RunRecord* record = nullptr;
  const std::vector<FilterMetrics>* metrics = nullptr;
  std::vector<ReportFilter> filters;  // parallel to record->filters
  std::vector<ReportImage> comparison;  // comparison figure and plots (several filters)
  std::string date_text;
  std::string version;
  double ellipse_sigma = 3.0;
  double ellipse_magnification = 1.0;
  bool frames_drawn = true;
  std::vector<std::string> notes;
};

std::string base64(const std::string& bytes);
std::string html_escape(const std::string& text);
// The metrics of the filter with this name, or nullptr.
const FilterMetrics* find_metrics(const std::vector<FilterMetrics>& metrics, const std::string& name);

std::string report_html(const ReportInput& input);

}  // namespace slamlab::render
