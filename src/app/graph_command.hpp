#pragma once

// `slamlab graph FILE [--out DIR] [--robust huber:1.0] ...`: solve a graph file (g2o 2-D or
// victoria_park.txt) with the smoother's solver and write the solution.

#include <string>

namespace CLI {
class App;
}

namespace slamlab {

struct GraphArgs {
  std::string path;
  std::string out_dir;  // empty: out/graph-<file stem>
  std::string robust = "none";
  // Victoria Park from chained odometry needs 169 (bench/README.md, "Smoother").
  int max_iterations = 500;
  bool no_covariance = false;
  bool no_figure = false;
};

// Adds the `graph` subcommand; returns it, so the caller can test `if (*cmd)` after parsing.
CLI::App* add_graph_subcommand(CLI::App& app, GraphArgs& args);

// Bad input (a file that cannot be read, a bad line, a bad option) prints one message and
// returns 2 with nothing written; a solve that fails returns 1.
int graph_command(const GraphArgs& args);

}  // namespace slamlab
