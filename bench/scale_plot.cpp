// Draws bench/README.md's scale figure with the plotting module (render/plot.hpp): mean and
// slowest step against the map size, log-log, from a CSV of measured results.
// Usage: scale_plot results.csv out.png
// CSV header: series,landmarks,mean_us,max_us (one row per series and map size; the rows of a
// series in ascending size; max_us empty when not measured).

#include <cairo.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "render/plot.hpp"
#include "render/style.hpp"
#include "render/surfaces.hpp"

namespace {

using slamlab::render::PlotSpec;
using slamlab::render::Series;

struct Row {
  double landmarks = 0, mean_us = 0, max_us = -1;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: scale_plot results.csv out.png\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  std::string line;
  if (!in || !std::getline(in, line) || line != "series,landmarks,mean_us,max_us") {
    std::fprintf(stderr, "%s: expected the header series,landmarks,mean_us,max_us\n", argv[1]);
    return 2;
  }
  std::vector<std::string> order;
  std::map<std::string, std::vector<Row>> rows;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::stringstream fields(line);
    std::string name, landmarks, mean, max;
    std::getline(fields, name, ',');
    std::getline(fields, landmarks, ',');
    std::getline(fields, mean, ',');
    std::getline(fields, max, ',');
    Row r;
    try {
      r.landmarks = std::stod(landmarks);
      r.mean_us = std::stod(mean);
      if (!max.empty()) r.max_us = std::stod(max);
    } catch (const std::exception&) {
      std::fprintf(stderr, "%s: line %d: expected numbers for landmarks, mean_us, max_us\n",
                   argv[1], number);
      return 2;
    }
    if (!rows.count(name)) order.push_back(name);
    rows[name].push_back(r);
  }
  PlotSpec spec;
  spec.title = "Step time against the map size (15 sightings a step)";
  spec.x_label = "landmarks in the map";
  spec.y_label = "step [ms]";
  spec.log_x = spec.log_y = true;
  spec.note = "solid: mean step; dashed: slowest step";
  // Okabe-Ito, one colour a series (the estimators' own colours would repeat: dense and
  // compressed are one estimator).
  const unsigned palette[] = {0xE69F00, 0x56B4E9, 0x009E73, 0xD55E00, 0x0072B2, 0xCC79A7};
  spec.x_min = 80.0;
  spec.x_max = 14000.0;  // room for the last tick's label
  for (std::size_t i = 0; i < order.size(); ++i) {
    const slamlab::render::Rgba colour =
        slamlab::render::Rgba::hex(palette[i % (sizeof palette / sizeof palette[0])]);
    Series mean, slowest;
    mean.label = order[i];
    mean.colour = slowest.colour = colour;
    slowest.dash_px = {6.0, 4.0};
    for (const Row& r : rows[order[i]]) {
      mean.x.push_back(r.landmarks);
      mean.y.push_back(r.mean_us / 1000.0);
      if (r.max_us > 0) {
        slowest.x.push_back(r.landmarks);
        slowest.y.push_back(r.max_us / 1000.0);
      }
    }
    Series points = mean;
    points.kind = Series::Kind::kPoints;
    points.label.clear();
    points.point_radius_px = 3.0;
    spec.series.push_back(mean);
    spec.series.push_back(points);
    if (!slowest.x.empty()) spec.series.push_back(slowest);
  }
  const slamlab::render::DrawFunction draw = [&spec](cairo_t* cr, double w, double h) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    const slamlab::render::PixelRect panel{0, 0, w, h};
    slamlab::render::draw_plot(cr, spec, slamlab::render::layout_plot(spec, panel, 14.0), 14.0);
  };
  std::string error;
  if (!slamlab::render::save_png(draw, 960, 600, argv[2], &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  return 0;
}
