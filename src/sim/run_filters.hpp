#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/estimator.hpp"
#include "record/run_record.hpp"
#include "sim/simulation.hpp"

namespace slamlab {

struct FilterRunOptions {
  Problem problem = Problem::kSlam;
  std::vector<std::string> filters{"ekf"};
  UnscentedParams unscented;
  // Landmark snapshots are kept every this many steps (and at the last step): what frames
  // and the 3-D view need, without storing the whole map at every step.
  int snapshot_every = 1;
  std::function<void(int done, int total)> progress;  // may be empty
};

// The estimator setup a simulation implies: the true initial pose with Sigma_0, the noise
// model the world was simulated with, and in localization the true map.
EstimatorSetup estimator_setup(const SimulationOptions& sim, Problem problem,
                               const UnscentedParams& unscented);

// Runs every listed filter over the same simulated steps (the same commands and scans) and
// collects the run record. A filter whose operation fails is marked "diverged" at that step
// and stops; the others go on. Throws std::invalid_argument for an unknown filter name.
RunRecord run_filters(const SimulationOptions& sim, const SimulatedRun& run,
                      const FilterRunOptions& options);

}  // namespace slamlab
