#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/association_params.hpp"
#include "core/estimator.hpp"
#include "core/estimator_registry.hpp"
#include "record/run_record.hpp"

namespace slamlab {

// What a source (the simulation, a dataset reader, a slamlab log) hands the run loop.
struct RunInputs {
  // The inputs, step by step: times, commands, scans, the truth where known (true poses,
  // the sightings' truth), the map, the sensor's reach (sensor_max_range_m) and the run's
  // seed. No tracks yet; the loop fills mode, snapshot_every and filters.
  RunRecord record;
  // What every estimator of the run is built from: initial estimate, noise model, known
  // map (localization), unscented parameters, innovation gate, association and particle
  // settings. The loop derives each estimator's own setup from it (estimator_setup_for).
  EstimatorSetup setup;
  // Association methods of named estimators; the others use setup.association.method.
  std::vector<std::pair<std::string, AssociationMethod>> association_by_estimator;
};

struct RunLoopOptions {
  std::vector<std::string> estimators;  // names for make_estimator, run in this order
  // Landmark snapshots and particles are kept every this many steps (and at the last step):
  // what frames and the 3-D view need, without storing the whole map at every step.
  int snapshot_every = 1;
  std::function<void(int done, int total)> progress;  // after each estimator; may be empty
};

// The one place an estimator's setup is derived: the common setup with the estimator's
// association method, its random seed (estimator_random_seed of record.seed and its name,
// core/estimator_registry.hpp), and, where the common setup leaves them at 0, the association's
// candidate range (1.5 times the sensor's reach: a landmark predicted a little beyond it is still
// offered, as the predicted range is off by the pose error) and the sensor range the pruning's
// in-view test uses (the reach itself).
EstimatorSetup estimator_setup_for(const std::string& estimator_name, const RunInputs& inputs);

// Runs every listed estimator over the same steps (the same commands and scans) and returns
// the record with one track each, whatever the source: each estimator is built by
// make_estimator from estimator_setup_for and fed by feed_estimator. An estimator whose
// operation fails is marked "diverged" at that step and stops; the others go on. With an
// innovation gate, each Gaussian filter's count of gated-out sightings is added to
// record.parameters. Throws std::invalid_argument for an unknown estimator name.
RunRecord run_estimators(RunInputs inputs, const RunLoopOptions& options);

// Feeds the record's steps to one estimator and fills its track: the pose mean and
// covariance of every step, landmark snapshots every snapshot_every steps and at the last
// (SLAM), the step each landmark entered the map, the estimator's own time per step. A
// failed operation marks the track "diverged" at that step and stops it, keeping the map as
// it was before the failure.
void feed_estimator(Estimator* estimator, const RunRecord& record, bool slam, int snapshot_every,
                    FilterTrack* track);

}  // namespace slamlab
