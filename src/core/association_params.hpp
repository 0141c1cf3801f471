#pragma once

#include <algorithm>
#include <cmath>
#include <string>

namespace slamlab {

// How an estimator decides which landmark a sighting is of.
enum class AssociationMethod {
  kKnown,    // the sensor's identities are trusted (tau in docs/models.md)
  kNearest,  // Mahalanobis nearest neighbour with a chi-square gate
  kJcbb,     // joint compatibility branch and bound (Neira and Tardos 2001)
};

struct AssociationParams {
  AssociationMethod method = AssociationMethod::kKnown;
  // Individual compatibility: a pairing is possible when its squared Mahalanobis distance is
  // below the chi-square(2) quantile of this probability; JCBB's joint gate is the
  // chi-square(2 k) quantile of the same probability for k pairings. (Not the innovation
  // gate of InnovationGateParams, which refuses paired sightings as outliers.)
  double pairing_gate_probability = 0.99;
  // SLAM: an unpaired sighting outside this (wider) gate of every candidate starts a new
  // landmark; between the two gates it is ambiguous and left out.
  double new_landmark_probability = 0.9999;
  // A nonzero sighting signature only pairs with a landmark of the same nonzero signature
  // (the landmark class of docs/models.md); 0 on either side matches anything.
  bool use_signature = true;
  // Estimators only offer landmarks whose predicted range is at most this as candidates
  // (0: every landmark). The run sets it from the sensor's reach with a margin.
  double candidate_range_m = 0.0;
  // JCBB search budget in steps (tree nodes and pairings tried): beyond it the best hypothesis
  // found so far is kept (deterministically), so heavy clutter cannot stall a step.
  long jcbb_max_nodes = 1000000;
  // Landmark existence (SLAM with nearest/JCBB only): a landmark is removed when
  // the scans that predicted it in view without pairing a sighting with it outnumber the
  // sightings paired with it (the founding one included) by this many; 0: never removed.
  // The counter of Montemerlo et al. 2003, section 4, with unit steps (Probabilistic
  // Robotics 13.6 gives the log-odds form; with a fixed hit and miss rate it is the same
  // test). Known identities ignore it: their landmarks are the sensor's, not guesses.
  int prune_misses = 0;
  // The sensor's reach as the estimator knows it (0: unknown, so nothing counts as in
  // view). A landmark is in view when its predicted range plus kPruneViewSigmas standard
  // deviations of it (pose, landmark and sensor noise) is within this.
  double sensor_range_m = 0.0;
  // And the rest of the sensor's view, for a sensor that does not see all around or close by:
  // in view also needs the predicted bearing within +-sensor_half_fov_rad (0: all around) and
  // the predicted range at least sensor_min_range_m, each with the same margin of
  // kPruneViewSigmas standard deviations.
  double sensor_half_fov_rad = 0.0;
  double sensor_min_range_m = 0.0;

  bool is_valid(std::string* why) const {
    auto refuse = [why](const char* reason) {
      if (why) *why = reason;
      return false;
    };
    auto probability = [](double p) { return std::isfinite(p) && p > 0.0 && p < 1.0; };
    if (!probability(pairing_gate_probability)) {
      return refuse("association pairing_gate_probability must be in (0, 1)");
    }
    if (!probability(new_landmark_probability) ||
        new_landmark_probability < pairing_gate_probability) {
      return refuse(
          "association new_landmark_probability must be in [pairing_gate_probability, 1)");
    }
    if (!(std::isfinite(candidate_range_m) && candidate_range_m >= 0.0)) {
      return refuse("association candidate_range_m must be >= 0 (0: every landmark)");
    }
    if (!(std::isfinite(sensor_range_m) && sensor_range_m >= 0.0)) {
      return refuse("association sensor_range_m must be >= 0 (0: unknown)");
    }
    if (!(std::isfinite(sensor_half_fov_rad) && sensor_half_fov_rad >= 0.0)) {
      return refuse("association sensor_half_fov_rad must be >= 0 (0: all around)");
    }
    if (!(std::isfinite(sensor_min_range_m) && sensor_min_range_m >= 0.0)) {
      return refuse("association sensor_min_range_m must be >= 0");
    }
    if (jcbb_max_nodes < 1) return refuse("association jcbb_max_nodes must be >= 1");
    if (prune_misses < 0) return refuse("association prune_misses must be >= 0 (0: never)");
    return true;
  }
};

// The margin of the in-view test above: a landmark that may lie just outside the reach is
// not blamed for being unseen.
inline constexpr double kPruneViewSigmas = 2.0;

// The in-view test of prune_misses for a predicted (range, bearing) with the variances of
// each (pose, landmark and sensor noise).
inline bool predicted_in_view(const AssociationParams& a, double range_m, double range_var,
                              double bearing_rad, double bearing_var) {
  const double range_margin = kPruneViewSigmas * std::sqrt(std::max(0.0, range_var));
  if (!(range_m + range_margin <= a.sensor_range_m)) return false;
  if (!(range_m - range_margin >= a.sensor_min_range_m)) return false;
  if (a.sensor_half_fov_rad > 0.0) {
    const double bearing_margin = kPruneViewSigmas * std::sqrt(std::max(0.0, bearing_var));
    if (!(std::abs(bearing_rad) + bearing_margin <= a.sensor_half_fov_rad)) return false;
  }
  return true;
}

// "known", "nearest", "jcbb".
inline const char* association_method_name(AssociationMethod method) {
  switch (method) {
    case AssociationMethod::kNearest:
      return "nearest";
    case AssociationMethod::kJcbb:
      return "jcbb";
    case AssociationMethod::kKnown:
      break;
  }
  return "known";
}

}  // namespace slamlab
