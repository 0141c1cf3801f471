#pragma once

// What the report shows of the 3-D view, beside the 2-D ReportInput (report.hpp).

#include <string>
#include <vector>

#include "render/report.hpp"

namespace slamlab::render {

struct View3dReportFilter {
  ReportImage figure;                          // figures/<filter>_3d.png (png bytes)
  std::vector<std::string> player_frames_png;  // PNG bytes per player frame
  std::vector<int> player_steps;
  std::vector<double> player_times_s;
  std::string video_mp4;   // bytes; empty when not embedded
  std::string video_note;  // what happened to the video
};

struct View3dReport {
  bool requested = false;    // false: the report has no 3-D sections at all
  std::string unavailable;   // non-empty: why the 3-D view is missing (OpenGL failed)
  std::string camera;        // "fixed" or "follow"
  double heading_scale_m_per_rad = 0.0;
  std::vector<View3dReportFilter> filters;  // parallel to record->filters
};

// The report with a 3-D section per filter (figure, player, video) after its animation.
std::string report_html(const ReportInput& input, const View3dReport& view3d);

}  // namespace slamlab::render
