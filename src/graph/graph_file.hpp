#pragma once

// Graph files: the g2o 2-D format (VERTEX_SE2, VERTEX_XY, EDGE_SE2, EDGE_SE2_XY; information
// matrices as upper triangles, row by row) and the Victoria Park graph of GTSAM
// (victoria_park.txt: ODOMETRY and LANDMARK lines with covariances).

#include <iosfwd>
#include <string>

#include "graph/pose_graph.hpp"

namespace slamlab::graph {

// Reads a g2o file's text. Comment lines (#) and blank lines are skipped; any other tag, a
// missing or non-numeric field, extra fields, an edge to an undeclared vertex, or an
// information matrix that is not positive definite is refused with "FILE:LINE: ..." in *why.
// The first VERTEX_SE2 is the gauge (held fixed); FIX lines are refused like other tags.
bool parse_g2o(std::istream& in, const std::string& file_name, PoseGraph* graph, std::string* why);

// Reads victoria_park.txt: `ODOMETRY i j dx dy dtheta c11 c12 c13 c22 c23 c33` and
// `LANDMARK i l x y c11 c12 c22` (landmark l in pose i's frame). The six and three values
// are read as the upper triangle of a covariance (GTSAM's reading: the odometry triple
// 1e-4, 4e-6, 4e-6 is then sigma 1 cm, 2 mm, 2 mrad per step, the size of one step of a
// car at 40 Hz; read as iSAM's square-root information the same numbers would mean sigma
// 10^4 m per step). The file has no vertices: poses start from chaining the odometry at
// the origin, each landmark from its first sighting.
bool parse_victoria_graph(std::istream& in, const std::string& file_name, PoseGraph* graph,
                          std::string* why);

// Either format by the file's first tag (ODOMETRY or LANDMARK: Victoria Park; else g2o).
// A file that cannot be opened is refused naming it.
bool read_graph_file(const std::string& path, PoseGraph* graph, std::string* why);

// The graph as g2o text, every number with 17 significant digits (reads back bit for bit).
// Range-bearing sightings, which g2o's 2-D types do not have, are written as EDGE_SE2_XY:
// z = r (cos phi, sin phi) with the covariance mapped through that function's Jacobian
// (to_relative_xy). A prior is not written (g2o's gauge is the first vertex).
std::string format_g2o(const PoseGraph& graph);

// The graph with every range-bearing sighting turned into a relative-(x, y) one as
// format_g2o writes it.
PoseGraph to_relative_xy(const PoseGraph& graph);

}  // namespace slamlab::graph
