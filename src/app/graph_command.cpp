#include "app/graph_command.hpp"

#include <cairo.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "graph/graph_file.hpp"
#include "graph/pose_graph.hpp"
#include "io/atomic_file.hpp"
#include "render/plot.hpp"
#include "render/png_writer.hpp"

namespace slamlab {
namespace {

std::string number(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

// The initial guess (grey) and the solution (coloured): trajectory as a line, landmarks as
// points, on equal axes.
bool draw_graph(const graph::PoseGraph& initial, const graph::PoseGraph& solved,
                const std::string& title, const std::string& path, std::string* error) {
  using render::Series;
  double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
  auto grow = [&](double x, double y) {
    lo_x = std::min(lo_x, x);
    hi_x = std::max(hi_x, x);
    lo_y = std::min(lo_y, y);
    hi_y = std::max(hi_y, y);
  };
  for (const auto* g : {&initial, &solved}) {
    for (const auto& p : g->poses) grow(p.pose(0), p.pose(1));
    for (const auto& l : g->landmarks) grow(l.position_m(0), l.position_m(1));
  }
  const double half = 0.55 * std::max({hi_x - lo_x, hi_y - lo_y, 1e-3});
  const double cx = 0.5 * (lo_x + hi_x);
  const double cy = 0.5 * (lo_y + hi_y);
  render::PlotSpec spec;
  spec.title = title;
  spec.x_label = "x [m]";
  spec.y_label = "y [m]";
  spec.x_min = cx - half;
  spec.x_max = cx + half;
  spec.y_min = cy - half;
  spec.y_max = cy + half;
  auto path_of = [](const graph::PoseGraph& g, Series s) {
    for (const auto& p : g.poses) {
      s.x.push_back(p.pose(0));
      s.y.push_back(p.pose(1));
    }
    return s;
  };
  auto points_of = [](const graph::PoseGraph& g, Series s) {
    for (const auto& l : g.landmarks) {
      s.x.push_back(l.position_m(0));
      s.y.push_back(l.position_m(1));
    }
    return s;
  };
  Series s_init;
  s_init.label = "initial poses";
  s_init.colour = render::Rgba::hex(0xaaaaaa);
  s_init.line_width_px = 1.0;
  spec.series.push_back(path_of(initial, s_init));
  Series s_pose;
  s_pose.label = "solved poses";
  s_pose.colour = render::Rgba::hex(0x0072b2);
  s_pose.line_width_px = 1.2;
  spec.series.push_back(path_of(solved, s_pose));
  if (!solved.landmarks.empty()) {
    Series l_init;
    l_init.kind = Series::Kind::kPoints;
    l_init.label = "initial landmarks";
    l_init.colour = render::Rgba::hex(0xbbbbbb);
    l_init.point_radius_px = 2.0;
    spec.series.push_back(points_of(initial, l_init));
    Series l_sol;
    l_sol.kind = Series::Kind::kPoints;
    l_sol.label = "solved landmarks";
    l_sol.colour = render::Rgba::hex(0xd55e00);
    l_sol.point_radius_px = 2.5;
    spec.series.push_back(points_of(solved, l_sol));
  }
  const int size_px = 1000;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, size_px, size_px);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_paint(cr);
  const render::PixelRect panel{0.0, 0.0, static_cast<double>(size_px),
                                static_cast<double>(size_px)};
  render::draw_plot(cr, spec, render::layout_plot(spec, panel));
  cairo_destroy(cr);
  const bool ok = render::write_png(surface, path, error);
  cairo_surface_destroy(surface);
  return ok;
}

}  // namespace

CLI::App* add_graph_subcommand(CLI::App& app, GraphArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "graph",
      "Solve a pose-landmark graph file (g2o 2-D: VERTEX_SE2, VERTEX_XY, EDGE_SE2, EDGE_SE2_XY; "
      "or victoria_park.txt) by nonlinear least squares and write trajectory.csv, "
      "landmarks.csv, solve.json and graph.png");
  cmd->add_option("file", args.path, "Graph file")->required();
  cmd->add_option("--out", args.out_dir, "Output folder (default out/graph-<file name>)");
  cmd->add_option("--robust", args.robust,
                  "Robust loss on every factor: none, huber[:SCALE] or cauchy[:SCALE] (SCALE in "
                  "standard deviations, default 1)");
  cmd->add_option("--max-iterations", args.max_iterations, "Levenberg-Marquardt iterations")
      ->check(CLI::Range(1, 10000));
  cmd->add_flag("--no-covariance", args.no_covariance,
                "Skip the marginal covariances (the landmarks.csv and trajectory.csv "
                "covariance columns are then empty)");
  cmd->add_flag("--no-figure", args.no_figure, "Do not draw graph.png");
  return cmd;
}

int graph_command(const GraphArgs& args) {
  graph::SolveOptions options;
  std::string why;
  if (!graph::parse_robust_loss(args.robust, &options.loss, &options.loss_scale, &why)) {
    throw UsageError("graph: --robust: " + why);
  }
  options.max_iterations = args.max_iterations;
  options.covariances = !args.no_covariance;
  graph::PoseGraph g;
  if (!graph::read_graph_file(args.path, &g, &why) || !graph::validate_graph(g, &why)) {
    std::fprintf(stderr, "slamlab graph: %s\n", why.c_str());
    return 2;
  }
  const std::string stem = std::filesystem::path(args.path).stem().string();
  const std::string out = args.out_dir.empty() ? "out/graph-" + stem : args.out_dir;
  const graph::PoseGraph initial = g;
  graph::GraphCovariances cov;
  const graph::SolveSummary s = graph::solve_graph(&g, options, &cov);
  if (!s.usable) {
    std::fprintf(stderr, "slamlab graph: %s: the solve failed: %s\n", args.path.c_str(),
                 s.termination.c_str());
    return 1;
  }
  std::filesystem::create_directories(out);
  std::string trajectory = "id,x_m,y_m,theta_rad,var_x_m2,cov_xy_m2,var_y_m2,var_theta_rad2\n";
  for (std::size_t i = 0; i < g.poses.size(); ++i) {
    const auto& p = g.poses[i];
    trajectory += std::to_string(p.id) + "," + number(p.pose(0)) + "," + number(p.pose(1)) + "," +
                  number(p.pose(2));
    if (i < cov.poses.size() && cov.poses[i]) {
      const Eigen::Matrix3d& c = *cov.poses[i];
      trajectory += "," + number(c(0, 0)) + "," + number(c(0, 1)) + "," + number(c(1, 1)) + "," +
                    number(c(2, 2));
    } else {
      trajectory += ",,,,";
    }
    trajectory += '\n';
  }
  std::string landmarks = "id,x_m,y_m,var_x_m2,cov_xy_m2,var_y_m2\n";
  for (std::size_t i = 0; i < g.landmarks.size(); ++i) {
    const auto& l = g.landmarks[i];
    landmarks +=
        std::to_string(l.id) + "," + number(l.position_m(0)) + "," + number(l.position_m(1));
    if (i < cov.landmarks.size() && cov.landmarks[i]) {
      const Eigen::Matrix2d& c = *cov.landmarks[i];
      landmarks += "," + number(c(0, 0)) + "," + number(c(0, 1)) + "," + number(c(1, 1));
    } else {
      landmarks += ",,,";
    }
    landmarks += '\n';
  }
  nlohmann::ordered_json j;
  j["file"] = args.path;
  j["poses"] = g.poses.size();
  j["landmarks"] = g.landmarks.size();
  j["odometry_edges"] = g.odometry.size();
  j["landmark_edges"] = g.sightings.size();
  j["robust_loss"] = graph::robust_loss_name(options.loss);
  j["robust_scale"] = options.loss_scale;
  j["initial_cost"] = s.initial_cost;
  j["final_cost"] = s.final_cost;
  j["iterations"] = s.iterations;
  j["converged"] = s.converged;
  j["solve_time_s"] = s.time_s;
  j["termination"] = s.termination;
  j["covariances"] =
      options.covariances ? (s.covariance_ok ? "ok" : s.covariance_message) : "not computed";
  write_file_atomically(out + "/trajectory.csv", trajectory);
  write_file_atomically(out + "/landmarks.csv", landmarks);
  write_file_atomically(out + "/solve.json", j.dump(2) + "\n");
  if (!args.no_figure) {
    std::string error;
    const std::string title = std::filesystem::path(args.path).filename().string() +
                              ": initial (grey) and solved, " + std::to_string(s.iterations) +
                              " iterations";
    if (!draw_graph(initial, g, title, out + "/graph.png", &error)) {
      std::fprintf(stderr, "slamlab graph: %s\n", error.c_str());
      return 1;
    }
  }
  std::printf("%s: %zu poses, %zu landmarks; cost %.6g -> %.6g in %d iterations, %.3f s (%s)\n",
              args.path.c_str(), g.poses.size(), g.landmarks.size(), s.initial_cost, s.final_cost,
              s.iterations, s.time_s, s.converged ? "converged" : "not converged");
  std::printf("wrote %s/{trajectory.csv,landmarks.csv,solve.json%s}\n", out.c_str(),
              args.no_figure ? "" : ",graph.png");
  return 0;
}

}  // namespace slamlab
