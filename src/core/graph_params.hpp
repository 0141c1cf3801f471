#pragma once

#include <cmath>
#include <string>

namespace slamlab {

// The smoother `graph` (core/graph_slam.hpp): full SLAM by nonlinear least squares.
struct GraphParams {
  enum class Loss { kNone, kHuber, kCauchy };
  // Re-solve the graph so far every this many steps during the run, so the estimate shown
  // as the run goes is the smoother's; 0: solve only once, at the end.
  int resolve_every = 0;
  // Robust loss on every odometry and sighting factor, with its scale on the whitened
  // residual's norm (standard deviations).
  Loss loss = Loss::kNone;
  double loss_scale = 1.0;
  int max_iterations = 100;  // Levenberg-Marquardt iterations per solve

  bool is_valid(std::string* why) const {
    if (resolve_every < 0 || resolve_every > 1000000) {
      if (why) *why = "graph resolve_every must be from 0 (only at the end) to 1000000 steps";
      return false;
    }
    if (!(std::isfinite(loss_scale) && loss_scale > 0.0)) {
      if (why) *why = "graph robust loss scale must be > 0";
      return false;
    }
    if (max_iterations < 1 || max_iterations > 10000) {
      if (why) *why = "graph max_iterations must be from 1 to 10000";
      return false;
    }
    return true;
  }
};

}  // namespace slamlab
