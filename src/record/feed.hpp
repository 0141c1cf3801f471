#pragma once

#include "core/estimator.hpp"
#include "record/run_record.hpp"

namespace slamlab {

// Feeds the record's steps (commands and scans; simulated or replayed) to one estimator and
// fills its track: the pose mean and covariance of every step, landmark snapshots every
// snapshot_every steps and at the last (SLAM), the step each landmark entered the map, the
// estimator's own time per step. A failed operation marks the track "diverged" at that
// step and stops it, keeping the map as it was before the failure.
void feed_estimator(Estimator* estimator, const RunRecord& record, bool slam,
                    int snapshot_every, FilterTrack* track);

}  // namespace slamlab
