#pragma once

#include <cmath>
#include <string>

namespace slamlab {

// Tentative landmarks (SLAM): a sighting that association leaves unpaired and outside the
// new-landmark gate of every mapped landmark starts a tentative landmark; only when it has
// been sighted confirm_sightings times (the founding sighting included) within
// confirm_window_s of its first sighting does it enter the map, with every sighting it
// gathered used. One not confirmed in time expires. Every estimator holds it in its state from
// its first sighting (FastSLAM: in each particle's map), so no sighting's information is
// delayed, and marginalizes it out on expiry (FastSLAM: a tombstone). A false sighting in a
// place the robot never looks at again then never becomes a landmark, while the existence
// counter (prune_misses) can only remove landmarks that are predicted in view again.
struct ProvisionalParams {
  // 1: off, every unpaired sighting starts a landmark in the state at once.
  int confirm_sightings = 1;
  double confirm_window_s = 5.0;

  bool enabled() const { return confirm_sightings > 1; }

  bool is_valid(std::string* why) const {
    if (confirm_sightings < 1 || confirm_sightings > 1000) {
      if (why) *why = "provisional confirm_sightings must be from 1 to 1000 (1: off)";
      return false;
    }
    if (!(std::isfinite(confirm_window_s) && confirm_window_s > 0.0)) {
      if (why) *why = "provisional confirm_window_s must be > 0";
      return false;
    }
    return true;
  }
};

}  // namespace slamlab
