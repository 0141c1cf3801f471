#pragma once

#include <Eigen/Core>

#include "core/random.hpp"

namespace slamlab::testing {

// A rows x cols matrix of independent standard normal entries from the seeded stream.
inline Eigen::MatrixXd random_matrix(int rows, int cols, RandomStream* rng) {
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m(r, c) = rng->normal();
  return m;
}

}  // namespace slamlab::testing
