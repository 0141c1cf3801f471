#pragma once

#include <string>
#include <vector>

#include "metrics/alignment.hpp"
#include "record/run_record.hpp"

namespace slamlab {

// metrics.json of a replay: that of the spec (metrics_json) with, per filter,
// landmark_rmse_aligned_m and position_rmse_aligned_m (null for localization) and the
// alignment when there is one, and the replay's source and whether it had true poses. No
// association block: a replay has no truth of its sightings to count outcomes against.
std::string replay_metrics_json(const RunRecord& record, const std::vector<ReplayScores>& scores);
// metrics.json, landmarks.csv and trajectory.csv into out_dir.
void write_replay_results(const RunRecord& record, const std::vector<ReplayScores>& scores,
                          const std::string& out_dir);

}  // namespace slamlab
