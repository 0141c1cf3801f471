#include "record/run_record.hpp"

#include <algorithm>

namespace slamlab {

const std::string& display_title(const RunRecord& record) {
  return record.title.empty() ? record.scenario_name : record.title;
}

const LandmarkSnapshot* snapshot_at(const FilterTrack& track, int step) {
  auto after =
      std::upper_bound(track.snapshots.begin(), track.snapshots.end(), step,
                       [](int s, const LandmarkSnapshot& snapshot) { return s < snapshot.step; });
  if (after == track.snapshots.begin()) return nullptr;
  return &*std::prev(after);
}

}  // namespace slamlab
