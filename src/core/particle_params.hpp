#pragma once

#include <cmath>
#include <string>

namespace slamlab {

// Settings of the sample-based estimators (pf, fastslam1, fastslam2).
struct ParticleParams {
  int count = 500;  // particles
  // Low-variance resampling when the effective sample size falls below this fraction of
  // the particle count (1: every update; 0: never).
  double resample_threshold = 0.5;

  bool is_valid(std::string* why) const {
    if (count < 1) {
      if (why) *why = "particle count must be >= 1";
      return false;
    }
    if (!(std::isfinite(resample_threshold) && resample_threshold >= 0.0 &&
          resample_threshold <= 1.0)) {
      if (why) *why = "particle resample_threshold must be in [0, 1]";
      return false;
    }
    return true;
  }
};

}  // namespace slamlab
