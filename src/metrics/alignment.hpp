#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "metrics/metrics.hpp"
#include "record/run_record.hpp"

namespace slamlab {

// A rigid motion of the plane (rotation, then translation; no scale).
struct RigidTransform2 {
  double rotation_rad = 0.0;
  Eigen::Vector2d translation_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
};

// The rigid motion T minimizing sum_i |T(from_i) - to_i|^2, in closed form: Umeyama,
// "Least-squares estimation of transformation parameters between two point patterns",
// IEEE PAMI 13(4), 1991, eqs. 38-40 without scale. In 2-D, with the centred points
// a_i = from_i - mean(from) and b_i = to_i - mean(to), the rotation angle is
//   theta = atan2(sum_i a_i x b_i, sum_i a_i . b_i)
// (the Kabsch case: always a proper rotation, never a reflection) and the translation
// t = mean(to) - R(theta) mean(from). Needs at least 2 point pairs of equal count (else
// empty).
std::optional<RigidTransform2> align_rigid_2d(const std::vector<Eigen::Vector2d>& from,
                                              const std::vector<Eigen::Vector2d>& to);

// A SLAM estimate scored against sparse reference positions (record.reference_fixes, GPS in
// its own frame): the estimated position at each fix time within the steps the track ran
// (linear between the steps around it), the rigid motion T of align_rigid_2d taking those
// onto the fixes, and reference_rmse_m = sqrt(mean_i |T(p(t_i)) - g_i|^2). The map: the final
// landmark count, and as spurious those with fewer than kSpuriousBelowSightings sightings
// (a trunk passed by is seen in several scans; one or two sightings are most likely
// clutter that was never re-observed).
inline constexpr int kSpuriousBelowSightings = 3;
struct ReferenceScores {
  int fixes_scored = 0;
  std::optional<double> reference_rmse_m;
  std::optional<double> reference_max_error_m;
  std::optional<RigidTransform2> alignment;  // estimate's frame -> reference frame
  int landmarks_mapped = 0;
  int landmarks_spurious = 0;
};
ReferenceScores score_against_fixes(const RunRecord& record, const FilterTrack& track);

// The spec's metrics (compute_metrics) and, for SLAM with truth, the scores after the best
// alignment of the estimated map onto the true one: the final map's landmarks with a true
// counterpart (same id) aligned by align_rigid_2d, then
//   landmark_rmse_aligned_m = sqrt(mean_i |T(m_i) - m_i*|^2) over those landmarks,
//   position_rmse_aligned_m = sqrt(mean_k |T(p_k) - p_k*|^2) over the steps the track ran,
// the estimated trajectory moved by the same T. They tell a map that is good up to the
// gauge freedom of SLAM (where the run fixed its frame) from one that is distorted.
struct ReplayScores {
  FilterMetrics metrics;
  std::optional<double> landmark_rmse_aligned_m;
  std::optional<double> position_rmse_aligned_m;
  std::optional<RigidTransform2> alignment;
  // Runs with record.reference_fixes: score_against_fixes.
  std::optional<ReferenceScores> reference;
};
ReplayScores score_replay(const RunRecord& record, const FilterTrack& track);

}  // namespace slamlab
