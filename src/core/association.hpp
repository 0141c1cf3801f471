#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/association_params.hpp"

namespace slamlab {

// The linearized problem of one scan: the sightings, and the candidate landmarks with
// their predicted measurement and Jacobians with respect to the pose and the landmark.
struct AssociationInput {
  std::vector<Eigen::Vector2d> z;  // (range_m, bearing_rad) per sighting
  std::vector<int> z_signature;    // 0 = unknown; same length as z (or empty: all unknown)
  struct Candidate {
    int id = 0;  // the estimator's landmark id (or known-map id)
    int signature = 0;
    Eigen::Vector2d z_hat = Eigen::Vector2d::Zero();  // predicted (range, bearing)
    Eigen::Matrix<double, 2, 3> H_pose = Eigen::Matrix<double, 2, 3>::Zero();
    Eigen::Matrix2d H_landmark = Eigen::Matrix2d::Zero();  // zero for a known-map landmark
    int offset = -1;  // row of its 2x2 block in P (3 + 2k), or -1 if known exactly
  };
  std::vector<Candidate> candidates;
  // Covariance of [pose; the candidates with offset >= 0]: at least 3x3.
  Eigen::MatrixXd P = Eigen::Matrix3d::Zero();
  Eigen::Matrix2d sensor_cov = Eigen::Matrix2d::Zero();  // Q
};

struct AssociationResult {
  // Per sighting: index into candidates, or -1 (unassigned).
  std::vector<int> candidate_of_z;
  // Per sighting: true when unassigned AND outside new_landmark_probability's gate of
  // every candidate (SLAM starts a landmark from it; localization ignores it).
  std::vector<bool> starts_landmark;
  // Per sighting: the smallest squared Mahalanobis distance to a signature-compatible
  // candidate (infinity without one), and for a pairing the joint NIS of the hypothesis.
  std::vector<double> nearest_d2;
  double joint_nis = 0.0;
  long nodes = 0;  // JCBB: tree nodes visited plus pairings tried (the cost; 0 for nearest)
  // JCBB: the search stopped at jcbb_max_nodes; candidate_of_z is the best hypothesis found
  // until then, not necessarily the best one.
  bool budget_exhausted = false;
};

// kKnown is not handled here (callers match identities themselves): every sighting
// comes back unassigned and starting nothing.
// kNearest: each sighting to its Mahalanobis-nearest compatible candidate (innovation
//   covariance H P H^T + Q of that pairing alone, bearing difference wrapped), greedy in
//   order of increasing distance so no candidate takes two sightings.
// kJcbb: joint compatibility branch and bound (Neira and Tardos, "Data association in
//   stochastic mapping using the joint compatibility test", IEEE T-RA 17(6), 2001): the
//   hypothesis with the most pairings whose JOINT innovation (stacked, with the full joint
//   covariance from P) passes the chi-square(2 * pairings) gate of pairing_gate_probability; ties
//   broken by the smaller joint NIS.
// Throws std::invalid_argument when the sizes do not fit (a caller's bug).
AssociationResult associate(const AssociationParams& params, const AssociationInput& input);

// How many associate() calls on this thread have ended with budget_exhausted, since the
// thread started: the run loop reads it around each step to count the steps of an estimator
// whose search ran out (estimators keep the best hypothesis silently).
long jcbb_budget_exhaustions_on_this_thread();

// Quantile of the chi-square distribution with an even number of degrees of freedom
// (dof = 2 k: the CDF is closed form, 1 - exp(-x/2) sum_{i<k} (x/2)^i / i!).
double chi_square_quantile_even_dof(int dof, double probability);

}  // namespace slamlab
