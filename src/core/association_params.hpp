#pragma once

namespace slamlab {

// How an estimator decides which landmark a sighting is of (issue 6).
enum class AssociationMethod {
  kKnown,    // the sensor's identities are trusted (the seed's tau)
  kNearest,  // Mahalanobis nearest neighbour with a chi-square gate
  kJcbb,     // joint compatibility branch and bound (Neira and Tardos 2001)
};

struct AssociationParams {
  AssociationMethod method = AssociationMethod::kKnown;
  // Individual compatibility: a pairing is possible when its squared Mahalanobis distance is
  // below the chi-square(2) quantile of this probability; JCBB's joint gate is the
  // chi-square(2 k) quantile of the same probability for k pairings.
  double gate_probability = 0.99;
  // SLAM: an unpaired sighting outside this (wider) gate of every candidate starts a new
  // landmark; between the two gates it is ambiguous and left out.
  double new_landmark_probability = 0.9999;
  // A nonzero sighting signature only pairs with a landmark of the same nonzero signature
  // (the seed's eq. (4)-(5) landmark class); 0 on either side matches anything.
  bool use_signature = true;
  // Estimators only offer landmarks whose predicted range is at most this as candidates
  // (0: every landmark). The run sets it from the sensor's reach with a margin.
  double candidate_range_m = 0.0;
  // JCBB search budget in tree nodes: beyond it the best hypothesis found so far is kept
  // (deterministically), so heavy clutter cannot stall a step.
  long jcbb_max_nodes = 1000000;
};

// "known", "nearest", "jcbb".
inline const char* association_method_name(AssociationMethod method) {
  switch (method) {
    case AssociationMethod::kNearest: return "nearest";
    case AssociationMethod::kJcbb: return "jcbb";
    case AssociationMethod::kKnown: break;
  }
  return "known";
}

}  // namespace slamlab
