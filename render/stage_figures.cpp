// The figures stage (final state of each estimator, in each view) and the plots stage.

#include <fstream>
#include <sstream>

#include "render/plots.hpp"
#include "render/stages.hpp"
#include "render/surfaces.hpp"

namespace slamlab::render {

namespace fs = std::filesystem;

void Progress::operator()(const std::string& stage, int done, int total) {
  if (!options_.progress) return;
  std::lock_guard<std::mutex> lock(mutex_);
  options_.progress(stage, done, total);
}

bool render_figures(const RunRecord& record, const SceneOptions& scene_options,
                    const fs::path& figures, const std::vector<std::unique_ptr<RunView>>& views,
                    Progress& progress, ReportInput* report, std::string* error) {
  const int estimator_count = static_cast<int>(record.filters.size());
  for (const std::unique_ptr<RunView>& view : views) {
    if (view->failed()) continue;
    const bool comparison = view->has_comparison_figure() && estimator_count > 1;
    const int total = estimator_count + (comparison ? 1 : 0);
    int done = 0;
    const std::string stage = "figures" + view->names().stage_suffix;
    ViewPainter* painter = view->main_painter();
    auto figure = [&](const std::vector<int>& estimators, const std::string& base,
                      const std::string& what, ReportImage* image) {
      const Scene scene = final_scene(record, estimators, scene_options);
      std::string e;
      const ViewPainter::Status status =
          painter->figure(scene, figures.string(), base, what, image, &e);
      if (status == ViewPainter::Status::kViewFailed) view->fail(e);
      if (status == ViewPainter::Status::kWriteFailed) *error = e;
      if (status != ViewPainter::Status::kOk) return status;
      progress(stage, ++done, total);
      return status;
    };
    for (int f = 0; f < estimator_count && painter != nullptr && !view->failed(); ++f) {
      const std::string& name = record.filters[static_cast<std::size_t>(f)].name;
      ReportImage& image = report->filters[static_cast<std::size_t>(f)].view(view->kind()).figure;
      if (figure({f}, name, name, &image) == ViewPainter::Status::kWriteFailed) return false;
    }
    if (comparison && painter != nullptr && !view->failed()) {
      std::vector<int> all(static_cast<std::size_t>(estimator_count));
      for (int f = 0; f < estimator_count; ++f) all[static_cast<std::size_t>(f)] = f;
      ReportImage image;
      const ViewPainter::Status status = figure(all, "comparison", "all filters", &image);
      if (status == ViewPainter::Status::kWriteFailed) return false;
      if (status == ViewPainter::Status::kOk) report->comparison.push_back(image);
    }
  }
  return true;
}

namespace {

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

bool render_plots(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                  const fs::path& figures, Progress& progress, ReportInput* report,
                  std::string* error) {
  const int estimator_count = static_cast<int>(record.filters.size());
  auto write_plot = [&](const PlotPage& page, const std::string& base, int height_px,
                        ReportImage* image) {
    const DrawFunction draw = [&page](cairo_t* cr, double w, double h) {
      draw_page(cr, page, w, h);
    };
    const fs::path stem = figures / base;
    const int width_px = 1200;
    if (!save_png(draw, width_px, height_px, stem.string() + ".png", error) ||
        !save_svg(draw, width_px, height_px, stem.string() + ".svg", error)) {
      return false;
    }
    image->svg = read_file(stem.string() + ".svg");
    return true;
  };
  auto metrics_for = [&](const std::vector<int>& filters) {
    std::vector<const FilterMetrics*> m;
    for (int f : filters)
      m.push_back(find_metrics(metrics, record.filters[static_cast<std::size_t>(f)].name));
    return m;
  };
  const bool truth = record.has_truth && !record.true_pose.empty();
  const bool slam = record.problem == Problem::kSlam;
  std::vector<int> all(static_cast<std::size_t>(estimator_count));
  for (int f = 0; f < estimator_count; ++f) all[static_cast<std::size_t>(f)] = f;
  int nis_plots = 0;
  for (int f = 0; f < estimator_count; ++f) nis_plots += has_nis(record, {f}) ? 1 : 0;
  if (estimator_count > 1 && has_nis(record, all)) ++nis_plots;
  const int plot_total =
      (estimator_count + (estimator_count > 1 ? 1 : 0)) * ((truth ? 1 : 0) + 1 + (slam ? 1 : 0)) +
      nis_plots;
  int plots_done = 0;
  auto plot_set = [&](const std::vector<int>& filters, const std::string& suffix,
                      std::vector<ReportImage>* images) {
    const std::string what = filters.size() > 1
                                 ? "all filters"
                                 : record.filters[static_cast<std::size_t>(filters[0])].name;
    // One plot: written as PNG and SVG, its caption and files in the report, progress told.
    auto plot = [&](const std::string& caption, const PlotPage& page, const std::string& name,
                    int height_px) {
      ReportImage image{caption + " (figures/" + name + ".png)", "", ""};
      if (!write_plot(page, name, height_px, &image)) return false;
      images->push_back(image);
      progress("plots", ++plots_done, plot_total);
      return true;
    };
    if (truth && !plot("Pose error of " + what + " against time, with the \u00b13\u03c3 envelope",
                       error_page(record, filters), "errors_" + suffix, 900))
      return false;
    if (!plot("Pose NEES of " + what + " against time, with the 95% chi-square band for 3 dof",
              nees_page(record, filters, metrics_for(filters)), "nees_" + suffix, 520))
      return false;
    if (has_nis(record, filters) &&
        !plot("NIS per degree of freedom of " + what +
                  " at each update step, with the 95% chi-square band of that step's dof",
              nis_page(record, filters), "nis_" + suffix, 520))
      return false;
    if (slam &&
        !plot("Final landmark error of " + what + " against the time the landmark was first seen",
              landmark_page(record, filters, metrics_for(filters)), "landmarks_" + suffix, 520))
      return false;
    return true;
  };
  for (int f = 0; f < estimator_count; ++f) {
    if (!plot_set({f}, record.filters[static_cast<std::size_t>(f)].name,
                  &report->filters[static_cast<std::size_t>(f)].plots)) {
      return false;
    }
  }
  return estimator_count <= 1 || plot_set(all, "comparison", &report->comparison);
}

}  // namespace slamlab::render
