#pragma once

#include <algorithm>
#include <functional>
#include <unordered_map>
#include <vector>

#include "core/estimator.hpp"
#include "core/landmark_grid.hpp"
#include "core/landmark_tree.hpp"
#include "core/random.hpp"

namespace slamlab {

// The linearized measurement of sighting i at pose x: its innovation z_i - h(x, m_i) (bearing
// wrapped) and the Jacobians of h with respect to the pose and the landmark mean m_i.
using LinearizedSighting =
    std::function<void(const Pose2& x, int i, Eigen::Vector2d* nu,
                       Eigen::Matrix<double, 2, 3>* H_pose, Eigen::Matrix2d* H_landmark)>;

// FastSLAM 2.0's proposal for one particle (Montemerlo et al., IJCAI 2003, section 3.2;
// Probabilistic Robotics Table 13.3, lines 10-12 and 14): starting from the motion prediction
// N(x_hat, P), each sighting of a mapped landmark in turn updates the pose Gaussian,
//   Sigma_x = [G_x^T S^-1 G_x + Sigma_x^-1]^-1,  mu_x += Sigma_x G_x^T S^-1 nu,
//   S = H_m Sigma_m H_m^T + Q,
// (computed in the equivalent Kalman form, which needs no inverse of a possibly singular
// P), and the particle's importance weight is the likelihood of the sightings with the pose
// marginalized, one factor per sighting with the innovation covariance
// G_x Sigma_x G_x^T + H_m Sigma_m H_m^T + Q of the pose Gaussian before that sighting.
// The product is the exact joint density of the sightings on a linear-Gaussian model.
struct Fastslam2Proposal {
  Pose2 mean = Pose2::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double log_weight = 0.0;
  bool ok = true;  // false when an innovation covariance was not positive definite
};
Fastslam2Proposal fastslam2_proposal(const Pose2& predicted, const Eigen::Matrix3d& motion_cov,
                                     const std::vector<Eigen::Matrix2d>& landmark_cov,
                                     const Eigen::Matrix2d& sensor_cov,
                                     const LinearizedSighting& linearize);

// FastSLAM 1.0 and 2.0 (Montemerlo et al., AAAI 2002 and IJCAI 2003; Probabilistic Robotics
// chapter 13): particles of robot paths, each with its own map of independent 2x2 landmark
// EKFs kept in a LandmarkTree, so a resampled copy shares its ancestor's landmarks and a step
// costs O(M log N) for M particles and N landmarks with known identities.
//
// - 1.0 samples the pose from the motion model (control noise M through the controls, R
//   added) and weighs by N(nu; H_m Sigma_m H_m^T + Q) per sighting.
// - 2.0 samples the pose from the motion prediction updated by the sightings
//   (fastslam2_proposal); without sightings of mapped landmarks, from the motion prediction.
// - A new landmark starts at the inverse sighting model from the particle's pose with
//   Sigma = J_z Q J_z^T (the pose is known per particle), and multiplies the weight by p0,
//   the density N(.; 0, Q) on the boundary of the new-landmark gate
//   (association.new_landmark_probability; 0.9999 with known identities, where p0 is the
//   same for every particle and so drops out).
// - Identities: setup.association.method kKnown trusts them (every particle then holds the
//   same landmarks in the same slots); kNearest and kJcbb associate per particle by
//   associate() (its landmarks within association.candidate_range_m as candidates). Each
//   particle files its landmarks by grid cell of their mean in a LandmarkGrid (cells of
//   candidate_range_m, shared between copies like the tree), so gathering the K candidates
//   reads the cells around the pose: O(M (log C + K log N)) per step for C occupied cells,
//   not a pass over the map. candidate_range_m <= 0 (every landmark a candidate) keeps the
//   pass over the whole map, O(M N).
// - Pruning (association.prune_misses, not with known identities): the existence counter
//   per particle (prune()); a removed landmark stays a tombstone in the tree, leaves the
//   grid and is skipped by association, landmarks() and landmark_count(). Without known
//   identities a landmark's id is its founding sighting's ordinal in the run.
// - Tentative landmarks (setup.provisional): a new landmark enters the particle's map at its
//   first sighting marked tentative, so its sightings shape the proposal and the weights when
//   they are made, exactly as with the list off; paired confirm_sightings times (the first
//   sighting included) within confirm_window_s it is confirmed and shown, otherwise it becomes
//   a tombstone (expired). Readers show only confirmed landmarks; provisional_landmarks() the
//   tentative ones.
// - landmarks(): with known identities the weighted mixture of the particles' Gaussians of
//   each landmark (mean sum w_i mu_i, covariance sum w_i (Sigma_i + d_i d_i^T)); otherwise
//   the map of the highest-weight particle. last_association(): with known identities the
//   shared decisions, otherwise those of the highest-weight particle.
// - In a localization setup the known map is ignored: FastSLAM maps the landmarks itself
//   (the scenario loader refuses that combination; make_estimator does not).
class FastSlam final : public Estimator {
 public:
  enum class Version { k1, k2 };
  FastSlam(const EstimatorSetup& setup, Version version);

  std::string name() const override { return version_ == Version::k1 ? "fastslam1" : "fastslam2"; }
  Status predict(const Control& u, double dt_s) override;
  Status update(const Scan& scan) override;

  Pose2 pose_mean() const override { return mean_; }
  Eigen::Matrix3d pose_covariance() const override { return cov_; }
  std::vector<LandmarkEstimate> landmarks() const override;
  int landmark_count() const override;
  std::vector<PoseSample> pose_samples() const override;
  std::vector<SightingAssociation> last_association() const override { return association_; }
  bool landmark_ids_are_sighting_ordinals() const override {
    return setup_.association.method != AssociationMethod::kKnown;
  }
  // The highest-weight particle's tombstones, in slot order (pruning).
  std::vector<int> removed_landmarks() const override;
  // The highest-weight particle's tentative landmarks (setup.provisional).
  std::vector<LandmarkEstimate> provisional_landmarks() const override;
  // The highest-weight particle's tentative landmarks started, confirmed and expired so far.
  int provisional_started() const {
    return best().tentative_confirmed + best().expired + static_cast<int>(best().tentative.size());
  }
  int provisional_confirmed() const { return best().tentative_confirmed; }
  int provisional_expired() const { return best().expired; }

  int weight_recoveries() const { return weight_recoveries_; }
  int resample_count() const { return resample_count_; }
  int particle_count() const { return static_cast<int>(particles_.size()); }
  // Gathers candidates by the pass over each particle's whole map that the LandmarkGrid
  // replaces (the same candidates in the same order, so the same bits): for the tests and
  // benchmarks that compare the two.
  void set_full_candidate_pass(bool on) { full_candidate_pass_ = on; }

 private:
  struct Particle {
    Pose2 pose = Pose2::Zero();
    // FastSLAM 2.0: the motion prediction N(predicted, motion_cov) not yet resolved by an
    // update (pose holds a draw from it meanwhile).
    Pose2 predicted = Pose2::Zero();
    Eigen::Matrix3d motion_cov = Eigen::Matrix3d::Zero();
    bool pending = false;
    LandmarkTree map;
    int removed = 0;    // tombstones in map (pruning)
    int expired = 0;    // tombstones in map of tentative landmarks (expired, or pruned)
    LandmarkGrid grid;  // map slots by the cell of their mean; off with known identities
    // The slots of its tentative landmarks, in the order started, with the time of their
    // first sighting on the estimator's clock and the sightings paired with them so far (the
    // first included; with known identities the same in every particle).
    struct Tentative {
      int slot = 0;
      double first_seen_s = 0.0;
      int sightings = 1;
    };
    std::vector<Tentative> tentative;
    int tentative_confirmed = 0;
    // The entry of slot in `tentative`, or its end.
    std::vector<Tentative>::iterator tentative_at(int slot) {
      return std::find_if(tentative.begin(), tentative.end(),
                          [&](const Tentative& t) { return t.slot == slot; });
    }
  };
  // What one particle makes of one sighting: a mapped slot, a new landmark, or nothing.
  struct Decision {
    int slot = -1;
    bool start = false;
  };
  // What became of a sighting's tentative landmark in one particle's update.
  enum class Held : char { kNone, kStarted, kPaired, kConfirmed };

  const Particle& best() const { return particles_[static_cast<std::size_t>(best_)]; }
  std::vector<Decision> decide(const Particle& p, const Scan& scan) const;
  // *held: per sighting, what became of the tentative landmark it started or was paired
  // with (setup.provisional; kNone otherwise).
  double update_particle(Particle* p, const Scan& scan, const std::vector<Decision>& d,
                         std::vector<Held>* held);
  // A new landmark from sighting z at pose, appended to the particle's map; tentative when
  // setup.provisional is on.
  void start_landmark(Particle* p, ParticleLandmark l, const Pose2& pose,
                      const Eigen::Vector2d& z) const;
  // The tentative landmarks paired in this update that reach confirm_sightings are
  // confirmed (marked in *held).
  void confirm_tentative(Particle* p, const std::vector<Decision>& decisions,
                         std::vector<Held>* held) const;
  // The particle's tentative landmarks whose window closed unconfirmed become tombstones
  // and leave the grid; returns their slots.
  std::vector<int> expire_tentative(Particle* p) const;
  // Known identities: the expired slots (the same in every particle) no longer hold their
  // ids, so a later sighting starts the landmark afresh.
  void forget_expired_ids(const std::vector<int>& slots);
  // The existence counter (association.prune_misses) of the particle's landmarks in view
  // at its pose that no sighting was paired with; those that fail it become tombstones and
  // leave the grid (a tentative one counts as expired).
  void prune(Particle* p, const std::vector<Decision>& decisions) const;
  void refresh_statistics();
  void resample();
  SightingAssociation to_association(const Particle& p, int new_id, const Decision& d,
                                     Held held) const;
  // The id a landmark started from sighting j of the scan gets: with known identities the
  // sensor's; otherwise the sighting's ordinal in the run, the same in every particle that
  // starts one from it (the sensor's ids, which clutter reports too, would name several).
  int new_landmark_id(const Sighting& o, std::size_t j) const;

  EstimatorSetup setup_;
  Version version_;
  RandomStream rng_;
  Eigen::Matrix2d control_sqrt_;
  Eigen::Matrix3d process_sqrt_;
  double log_p0_ = 0.0;
  std::vector<Particle> particles_;
  std::vector<double> log_w_;
  std::vector<double> weights_;
  int best_ = 0;  // highest-weight particle
  // Known identities: the slot of each landmark id, the same in every particle.
  std::unordered_map<int, int> slot_of_id_;
  std::vector<int> id_of_slot_;
  Pose2 mean_ = Pose2::Zero();
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();
  std::vector<SightingAssociation> association_;
  int weight_recoveries_ = 0;
  int sightings_fed_ = 0;  // sightings of the scans before the current one
  int resample_count_ = 0;
  bool resample_pending_ = false;  // decided by the last update, done by the next step
  bool full_candidate_pass_ = false;
  double clock_s_ = 0.0;  // the sum of the predictions' dt (tentative landmarks)
};

}  // namespace slamlab
