#pragma once

namespace slamlab {

// Settings of the particle filters (pf, fastslam1, fastslam2).
struct ParticleParams {
  int count = 500;  // particles
  // Low-variance resampling when the effective sample size falls below this fraction of
  // the particle count (1: every update; 0: never).
  double resample_threshold = 0.5;
};

}  // namespace slamlab
