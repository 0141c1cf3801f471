#pragma once

#include <cmath>

namespace slamlab {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;

// Wraps an angle to (-pi, pi], the convention of REP-103 and of the scenario contract.
inline double wrap_angle(double angle_rad) {
  // Most angles are already wrapped, and std::remainder is slow (a tenth of a Monte Carlo
  // run's time); it returns them unchanged, so this gives the same bits.
  if (angle_rad > -kPi && angle_rad <= kPi) return angle_rad;
  double wrapped = std::remainder(angle_rad, kTwoPi);  // in [-pi, pi]
  if (wrapped <= -kPi) wrapped += kTwoPi;
  return wrapped;
}

// Smallest signed difference a - b of two angles, in (-pi, pi].
inline double angle_diff(double a_rad, double b_rad) { return wrap_angle(a_rad - b_rad); }

}  // namespace slamlab
