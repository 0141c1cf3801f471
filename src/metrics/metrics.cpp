#include "metrics/metrics.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/angles.hpp"
#include "metrics/chi_square.hpp"

namespace slamlab {

std::optional<double> pose_nees(const Pose2& truth, const Pose2& mean, const Eigen::Matrix3d& cov) {
  Eigen::LLT<Eigen::Matrix3d> llt(cov);
  if (llt.info() != Eigen::Success) return std::nullopt;
  // A factor that exists but is numerically singular would give a meaningless huge value.
  const Eigen::Vector3d diag = llt.matrixL().toDenseMatrix().diagonal();
  if (diag.minCoeff() <= 1e-12 * diag.maxCoeff()) return std::nullopt;
  Eigen::Vector3d e = truth - mean;
  e(2) = angle_diff(truth(2), mean(2));
  const Eigen::Vector3d whitened = llt.matrixL().solve(e);
  return whitened.squaredNorm();
}

FilterMetrics compute_metrics(const RunRecord& record, const FilterTrack& track) {
  FilterMetrics m;
  m.name = track.name;
  m.status = track.status;
  m.reason = track.reason;
  m.diverged_step = track.diverged_step;
  m.runtime_us_per_step = track.runtime_us_per_step;

  const std::size_t steps = track.mean.size();
  const ChiSquareBand band = chi_square_band(3);
  double position_sq = 0.0, heading_sq = 0.0, nees_sum = 0.0;
  int nees_count = 0, nees_inside = 0;
  m.nees.assign(steps, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t k = 0; k < steps; ++k) {
    const Pose2& truth = record.true_pose[k];
    const Pose2& est = track.mean[k];
    position_sq += (truth.head<2>() - est.head<2>()).squaredNorm();
    heading_sq += std::pow(angle_diff(truth(2), est(2)), 2);
    if (std::optional<double> nees = pose_nees(truth, est, track.pose_cov[k])) {
      m.nees[k] = *nees;
      nees_sum += *nees;
      ++nees_count;
      if (band.contains(*nees)) ++nees_inside;
    }
  }
  if (steps > 0) {
    m.position_rmse_m = std::sqrt(position_sq / static_cast<double>(steps));
    m.heading_rmse_rad = std::sqrt(heading_sq / static_cast<double>(steps));
    m.final_position_error_m =
        (record.true_pose[steps - 1].head<2>() - track.mean[steps - 1].head<2>()).norm();
  }
  if (nees_count > 0) {
    m.anees = nees_sum / nees_count;
    m.nees_in_95_band = static_cast<double>(nees_inside) / nees_count;
  }

  // Sightings per landmark as fed to the filter, up to the last step it ran.
  std::unordered_map<int, int> sightings, first_seen;
  for (std::size_t k = 0; k < steps && k < record.scan.size(); ++k) {
    for (const Observation& o : record.scan[k]) {
      ++sightings[o.landmark_id];
      first_seen.try_emplace(o.landmark_id, static_cast<int>(k));
    }
  }
  std::unordered_map<int, const LandmarkEstimate*> mapped;
  if (!track.snapshots.empty()) {
    for (const LandmarkEstimate& e : track.snapshots.back().landmarks) mapped[e.id] = &e;
  }
  double landmark_sq = 0.0;
  for (const Landmark& l : record.true_landmarks) {
    LandmarkError row;
    row.id = l.id;
    row.true_x_m = l.x_m;
    row.true_y_m = l.y_m;
    auto s = sightings.find(l.id);
    row.observations = s == sightings.end() ? 0 : s->second;
    auto f = first_seen.find(l.id);
    row.first_seen_step = f == first_seen.end() ? -1 : f->second;
    if (auto it = mapped.find(l.id); it != mapped.end()) {
      const LandmarkEstimate& e = *it->second;
      row.mapped = true;
      row.est_x_m = e.mean_m.x();
      row.est_y_m = e.mean_m.y();
      row.error_m = (e.mean_m - Eigen::Vector2d(l.x_m, l.y_m)).norm();
      row.std_x_m = std::sqrt(std::max(0.0, e.cov_m2(0, 0)));
      row.std_y_m = std::sqrt(std::max(0.0, e.cov_m2(1, 1)));
      landmark_sq += row.error_m * row.error_m;
      ++m.landmarks_mapped;
    }
    m.landmarks.push_back(row);
  }
  if (m.landmarks_mapped > 0) m.landmark_rmse_m = std::sqrt(landmark_sq / m.landmarks_mapped);
  return m;
}

}  // namespace slamlab
