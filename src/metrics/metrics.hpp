#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "record/run_record.hpp"

namespace slamlab {

// Normalized estimation error squared of a pose, e^T P^-1 e with the heading error wrapped
// (Bar-Shalom et al. 2001, section 5.4.2). Empty when P is not positive definite (for
// example at a start with zero initial covariance).
std::optional<double> pose_nees(const Pose2& truth, const Pose2& mean, const Eigen::Matrix3d& cov);

// One landmark of the true map against a filter's final map.
struct LandmarkError {
  int id = 0;
  double true_x_m = 0.0, true_y_m = 0.0;
  bool mapped = false;  // SLAM: entered the filter's map; localization: false
  double est_x_m = 0.0, est_y_m = 0.0;
  double error_m = 0.0;
  double std_x_m = 0.0, std_y_m = 0.0;
  int observations = 0;       // sightings of this landmark fed to the filter
  int first_seen_step = -1;   // -1: never seen
};

struct FilterMetrics {
  std::string name;
  std::string status = "ok";
  std::string reason;
  int diverged_step = -1;
  double position_rmse_m = 0.0;
  double heading_rmse_rad = 0.0;
  double final_position_error_m = 0.0;
  std::optional<double> landmark_rmse_m;  // SLAM with at least one mapped landmark
  int landmarks_mapped = 0;
  std::optional<double> anees;            // mean of the defined per-step pose NEES
  std::optional<double> nees_in_95_band;  // fraction of those inside the 3-dof 95% band
  double runtime_us_per_step = 0.0;

  std::vector<double> nees;  // per step; NaN where undefined
  std::vector<LandmarkError> landmarks;
};

// Scores a filter against the record's truth. Requires record.has_truth.
FilterMetrics compute_metrics(const RunRecord& record, const FilterTrack& track);

}  // namespace slamlab
