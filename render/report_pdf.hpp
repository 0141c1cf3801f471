#pragma once

// report.pdf: what report.html shows of a run, for print and coursework systems, minus the
// animation (a strip of selected frames instead). Figures and plots are vector graphics
// drawn by the same code as figures/*.svg|pdf.

#include <string>

#include "render/report.hpp"
#include "render/scene.hpp"

namespace slamlab::render {

// Digits of the landmark table (PDF and the test that reads it back): positions to the
// millimetre, errors and standard deviations to a tenth of one.
inline constexpr int kLandmarkPositionDecimals = 3;
inline constexpr int kLandmarkErrorDecimals = 4;
// Significant digits of the results (metrics) in both reports.
inline constexpr int kResultDigits = 4;
// Frames in the strip of each estimator.
inline constexpr int kStripFrames = 6;

// The report's bytes; `canvas_width`, `canvas_height` the frame size the figures are drawn
// at. Empty with the reason in *error when Cairo fails.
std::string report_pdf(const ReportInput& input, const SceneOptions& scene_options,
                       double canvas_width, double canvas_height, std::string* error);

}  // namespace slamlab::render
