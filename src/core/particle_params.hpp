#pragma once

#include <cmath>
#include <optional>
#include <string>

namespace slamlab {

// Settings of the sample-based estimators (pf, fastslam1, fastslam2).
struct ParticleParams {
  int count = 500;  // particles
  // Low-variance resampling when the effective sample size falls below this fraction of
  // the particle count (1: every update; 0: never).
  double resample_threshold = 0.5;

  // The first setting out of range: its key and what it must be. The one rule set: the
  // scenario (particles.KEY) and the log (its particles line) both report it. (The upper
  // bound of count is an input limit, input_checks::kMaxParticles, checked by the readers.)
  struct Invalid {
    const char* key;
    std::string expected;
  };
  std::optional<Invalid> first_invalid() const {
    if (count < 1) return Invalid{"count", "an integer >= 1"};
    if (!(std::isfinite(resample_threshold) && resample_threshold >= 0.0 &&
          resample_threshold <= 1.0)) {
      return Invalid{"resample_threshold", "a number from 0 to 1"};
    }
    return std::nullopt;
  }
  bool is_valid(std::string* why) const {
    const std::optional<Invalid> invalid = first_invalid();
    if (invalid && why)
      *why = std::string("particles ") + invalid->key + ": expected " + invalid->expected;
    return !invalid;
  }
};

}  // namespace slamlab
