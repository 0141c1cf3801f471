#pragma once

#include <cmath>
#include <string>

namespace slamlab {

// The innovation gate of the Gaussian filters, for real data with outliers: a sighting whose
// innovation has a squared Mahalanobis distance, with its own 2x2 block of S, above the
// chi-square(2) quantile of `probability` is left out of the update. Distinct from the data
// association's pairing gate (AssociationParams::pairing_gate_probability), which decides
// which landmark a sighting is of, not whether a paired sighting is believed.
struct InnovationGateParams {
  double probability = 0.0;  // 0: no gate, as the simulator
  // Lock-out protection: after this many gated-out sightings in a row, the next scan is
  // applied ungated, so a filter that drifted during a long blind stretch (with a covariance
  // too small to admit the true innovations) cannot reject every fix for good. 0: never reopen.
  int reopen_after = 5;

  bool is_valid(std::string* why) const {
    if (!(std::isfinite(probability) && probability >= 0.0 && probability <= 1.0)) {
      if (why) *why = "innovation gate probability must be in [0, 1] (0: no gate)";
      return false;
    }
    if (reopen_after < 0) {
      if (why) *why = "innovation gate reopen_after must be >= 0 (0: never reopen)";
      return false;
    }
    return true;
  }
};

}  // namespace slamlab
