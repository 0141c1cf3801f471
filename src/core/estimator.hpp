#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/association_params.hpp"
#include "core/consider_params.hpp"
#include "core/graph_params.hpp"
#include "core/innovation_gate_params.hpp"
#include "core/motion_model.hpp"
#include "core/particle_params.hpp"
#include "core/provisional_params.hpp"
#include "core/status.hpp"
#include "core/types.hpp"
#include "core/unscented.hpp"

namespace slamlab {

enum class Problem { kLocalization, kSlam };

// What a robot knows about its own noise: M, R and Q of docs/models.md as covariance matrices.
struct NoiseModel {
  // M, on the two numbers of Control as the motion model reads them: unicycle (v [m/s],
  // omega [rad/s]); car (encoder speed [m/s], steering angle [rad]).
  Eigen::Matrix2d control_cov = Eigen::Matrix2d::Zero();
  Eigen::Matrix3d process_cov = Eigen::Matrix3d::Zero();  // R, additive on (x, y, theta)
  Eigen::Matrix2d sensor_cov = Eigen::Matrix2d::Zero();   // Q, on (range [m], bearing [rad])
};

// Everything an estimator is constructed from. No ground truth beyond the initial estimate.
struct EstimatorSetup {
  Problem problem = Problem::kSlam;
  Pose2 initial_pose = Pose2::Zero();
  Eigen::Matrix3d initial_cov = Eigen::Matrix3d::Zero();  // Sigma_0
  NoiseModel noise;
  // How the pose moves under a control (never null; make_estimator refuses null).
  std::shared_ptr<const MotionModel> motion = unicycle_model();
  std::vector<Landmark> known_map;       // localization: the map; SLAM: ignored
  UnscentedParams unscented;             // UKF only
  InnovationGateParams innovation_gate;  // Gaussian filters (ekf, ukf) only
  ConsiderParams consider;               // ekf, ukf in localization only
  // Data association when identities are not trusted; known identities by default.
  AssociationParams association;
  // Sample-based estimators (pf, fastslam1, fastslam2) only.
  ParticleParams particles;
  // SLAM estimators (ekf, ukf, fastslam1, fastslam2): tentative landmarks before the state.
  ProvisionalParams provisional;
  // The smoother (graph) only.
  GraphParams graph;
  // Seed of the estimator's own random numbers (particle filters); the run derives it from
  // the scenario seed and the filter's name (not its place in the list), so runs repeat bit for
  // bit.
  std::uint64_t random_seed = 1;
};

// A weighted pose hypothesis of a sample-based estimator.
struct PoseSample {
  Pose2 pose = Pose2::Zero();
  double weight = 0.0;  // normalized: the weights of one estimator sum to 1
};

// What an estimator made of one sighting of the last scan.
struct SightingAssociation {
  // kProvisional: it started, or was paired with, a tentative (not yet confirmed) landmark
  // (ProvisionalParams); kNewLandmark also for the sighting that confirms one, with its id.
  enum class Kind { kMatched, kNewLandmark, kRejected, kProvisional };
  Kind kind = Kind::kMatched;
  // The estimator's landmark the sighting was used as (matched, newly started or
  // tentative); in localization the known map's id. -1 when rejected.
  int landmark_id = -1;
};

// The innovation of an update's correction: nu = z - z_hat stacked as (range [m], bearing
// [rad]) over the sightings that corrected the state, and its covariance S (2 rows and
// columns per sighting). Empty (size 0) when nothing corrected the state.
struct Innovation {
  Eigen::VectorXd nu;
  Eigen::MatrixXd S;
  int dof() const { return static_cast<int>(nu.size()); }
  // Normalized innovation squared nu^T S^-1 nu, chi-square with dof() degrees of freedom
  // for a consistent filter (Bar-Shalom, Li, Kirubarajan 2001, section 5.4.2). Empty when
  // there is no innovation or S is not positive definite.
  std::optional<double> nis() const;
};

// A smoother's final estimate of a whole run: one pose mean and covariance per step fed,
// and the final map.
struct SmoothedEstimate {
  std::vector<Pose2> mean;
  std::vector<Eigen::Matrix3d> pose_cov;
  std::vector<LandmarkEstimate> landmarks;
  // What the final solve reports (name, value), for the run's parameters.
  std::vector<std::pair<std::string, std::string>> notes;
};

// The one interface of every estimator: predict with a control over dt, update with the
// sightings of one scan, read the mean and covariance. Sample-based filters report
// their weighted sample mean and covariance here.
class Estimator {
 public:
  virtual ~Estimator() = default;

  virtual std::string name() const = 0;
  virtual Status predict(const Control& u, double dt_s) = 0;
  virtual Status update(const Scan& scan) = 0;

  virtual Pose2 pose_mean() const = 0;
  virtual Eigen::Matrix3d pose_covariance() const = 0;
  // SLAM: the landmarks mapped so far, in the order they entered the map. Localization: empty.
  virtual std::vector<LandmarkEstimate> landmarks() const = 0;
  virtual int landmark_count() const = 0;

  // Sample-based estimators: their current particles (poses and normalized weights), for
  // the pictures. Others: empty.
  virtual std::vector<PoseSample> pose_samples() const { return {}; }
  // One entry per sighting of the last update's scan, in scan order (for counting
  // association outcomes against the simulation's truth). Empty if not tracked.
  virtual std::vector<SightingAssociation> last_association() const { return {}; }
  // Whether a landmark started without known identities is named by the ordinal (1-based,
  // over the sightings of every scan given to update()) of the sighting that founded it.
  // FastSLAM does so, the same in every particle: its last_association() is the
  // highest-weight particle's, which may not be the one that founded a landmark of the final
  // map, and the ordinal names the founder all the same.
  virtual bool landmark_ids_are_sighting_ordinals() const { return false; }
  // The Gaussian filters: the innovation of the last update's correction, after the
  // innovation gate. Others (sample-based: no one Gaussian innovation): empty.
  virtual Innovation last_innovation() const { return {}; }
  // SLAM with landmark pruning: the ids of the landmarks removed from the map so
  // far, in the order removed (sample-based: those of the highest-weight particle). Empty
  // when nothing was removed or the estimator never removes.
  virtual std::vector<int> removed_landmarks() const { return {}; }
  // SLAM with tentative landmarks (ProvisionalParams): those not yet confirmed now
  // (sample-based: the highest-weight particle's). Empty when the list is off.
  virtual std::vector<LandmarkEstimate> provisional_landmarks() const { return {}; }
  // Smoothers: after the last step, the estimate of every step given all the steps (the
  // run loop then records it in place of the estimate made as the run went). A failed
  // final solve is a failure Status. Filters: nullopt, and they are not asked.
  virtual bool smooths() const { return false; }
  virtual std::optional<SmoothedEstimate> finish(Status* status) {
    *status = Status::ok();
    return std::nullopt;
  }
};

// Made from the table of core/estimator_registry.hpp (which says more).
// Names make_estimator accepts, in the order --help lists them.
std::vector<std::string> estimator_names();
// nullptr, with the reason in *why when given, for an unknown name, a problem the estimator
// does not solve, or invalid settings.
std::unique_ptr<Estimator> make_estimator(const std::string& name, const EstimatorSetup& setup,
                                          std::string* why = nullptr);

}  // namespace slamlab
