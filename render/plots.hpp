#pragma once

// The run's plots as data (PlotPage: stacked panels of PlotSpec), built from the record and
// the metrics, and drawn by the plotting module.

#include <cairo.h>

#include <string>
#include <vector>

#include "metrics/metrics.hpp"
#include "record/run_record.hpp"
#include "render/plot.hpp"

namespace slamlab::render {

struct PlotPage {
  std::string title;
  std::vector<PlotSpec> panels;  // stacked top to bottom
};

// Filters are given by index into record.filters; metrics[j] belongs to filters[j]
// (nullptr when missing). One index: that filter's plot; several: overlaid.
// x, y and heading error against time with their +-3 sigma envelopes (needs truth).
PlotPage error_page(const RunRecord& record, const std::vector<int>& filters);
// Pose NEES against time with the 95% chi-square band for 3 dof.
PlotPage nees_page(const RunRecord& record, const std::vector<int>& filters,
                   const std::vector<const FilterMetrics*>& metrics);
// NIS per degree of freedom (nu^T S^-1 nu / dof, dof = 2 x the sightings applied) at each
// update step against time, with the two-sided 95% band of chi-square(dof) / dof for that
// step's dof (of the first estimator with an innovation when several are overlaid) and the
// expected value 1. Divided by its dof, the NIS of steps with different numbers of sightings
// share one scale. Empty (no panel) when none of the filters reports an innovation.
PlotPage nis_page(const RunRecord& record, const std::vector<int>& filters);
// Whether any of the filters recorded an innovation (nis_page has something to draw).
bool has_nis(const RunRecord& record, const std::vector<int>& filters);
// SLAM: final landmark error against the time the landmark was first seen.
PlotPage landmark_page(const RunRecord& record, const std::vector<int>& filters,
                       const std::vector<const FilterMetrics*>& metrics);

void draw_page(cairo_t* cr, const PlotPage& page, double width, double height);

}  // namespace slamlab::render
