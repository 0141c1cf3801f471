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
};

}  // namespace slamlab
