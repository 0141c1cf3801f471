#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/estimator.hpp"
#include "record/run_loop.hpp"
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

// What the run loop gets from a simulated run: every step's time, true pose, command, scan
// and the truth of its sightings, the true map, the sensor's reach and the scenario seed;
// the estimators start from the true initial pose with Sigma_0, know the noise model the
// world was simulated with and, in localization, the true map, and take sim.estimators'
// association (per estimator as sim.estimators.association_by_filter says) and particle
// settings.
RunInputs simulated_inputs(const SimulationOptions& sim, const SimulatedRun& run, Problem problem,
                           const UnscentedParams& unscented);

// The setup the run loop derives for "ekf" (estimator_setup_for), with the scenario's
// common association method: for building one estimator by hand and for the saved log.
EstimatorSetup estimator_setup(const SimulationOptions& sim, Problem problem,
                               const UnscentedParams& unscented);

// Runs every listed filter over the simulated steps through the run loop (run_estimators)
// and returns the run record, with the truth of every sighting. Throws
// std::invalid_argument for an unknown filter name.
RunRecord run_filters(const SimulationOptions& sim, const SimulatedRun& run,
                      const FilterRunOptions& options);

}  // namespace slamlab
