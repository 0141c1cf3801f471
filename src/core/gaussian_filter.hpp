#pragma once

#include <memory>
#include <unordered_map>
#include <vector>

#include "core/consider.hpp"
#include "core/estimator.hpp"
#include "core/gaussian_state.hpp"
#include "core/provisional_params.hpp"

namespace slamlab {

// What EKF and UKF share: the Gaussian state, the bookkeeping of which sightings update the
// state and which start a landmark, and the readers of the Estimator interface. Subclasses
// supply the prediction, the correction and the landmark initialization.
class GaussianFilter : public Estimator {
 public:
  explicit GaussianFilter(const EstimatorSetup& setup);

  Status update(const Scan& scan) final;

  Pose2 pose_mean() const final { return state_.pose(); }
  Eigen::Matrix3d pose_covariance() const final { return state_.pose_cov(); }
  // The confirmed landmarks only: a tentative one in the state is not yet part of the map.
  std::vector<LandmarkEstimate> landmarks() const final;
  int landmark_count() const final {
    return state_.landmark_count() - static_cast<int>(tentative_.size());
  }

  // For benchmarks and callers that know their map size in advance.
  void reserve_landmarks(int count) { state_.reserve_landmarks(count); }

  // The Gaussian state, read-only (tests, benchmarks).
  const GaussianState& state() const { return state_; }
  // The compressed filter's settings (GaussianState::Compression).
  void set_compression(const GaussianState::Compression& c) { state_.set_compression(c); }

  // What the last update made of each sighting, for every association method.
  std::vector<SightingAssociation> last_association() const final { return last_association_; }

  // What the last update's correction applied (empty when it corrected nothing).
  Innovation last_innovation() const final { return last_innovation_; }

  // The consider block of known-map localization (null unless setup.consider is on).
  const ConsiderBlock* consider() const { return consider_.get(); }

  // Landmarks removed so far by the existence test, in the order removed.
  std::vector<int> removed_landmarks() const final { return removed_ids_; }

  // Sightings the innovation gate has left out so far (0 with the gate off).
  int gated_out_count() const { return gated_out_count_; }

  // Tentative landmarks (setup.provisional): in the state but not yet confirmed.
  std::vector<LandmarkEstimate> provisional_landmarks() const final;
  // Tentative landmarks started, confirmed and expired so far.
  int provisional_started() const { return tentative_started_; }
  int provisional_confirmed() const { return tentative_confirmed_; }
  int provisional_expired() const { return tentative_expired_; }

 protected:
  // A sighting of a landmark whose position is either in the state (slot >= 0) or known
  // (localization: slot = -1, known_position_m set).
  struct PairedSighting {
    Eigen::Vector2d z;  // (range, bearing)
    int slot = -1;
    Eigen::Vector2d known_position_m = Eigen::Vector2d::Zero();
    int landmark_id = -1;  // the known map's id (localization)
  };

  virtual Status correct(const std::vector<PairedSighting>& sightings) = 0;
  // The clock of the tentative landmarks: every prediction calls it (nothing when the list
  // is off).
  void advance_provisional(double dt_s);
  virtual Status add_landmark(int landmark_id, const Eigen::Vector2d& z) = 0;

  // State indices a correction touches: the robot, then each sighted in-state landmark once.
  // local_index[i] is the position of sighting i's landmark x-coordinate in that list
  // (-1 for a known-map landmark).
  static std::vector<int> involved_indices(const std::vector<PairedSighting>& sightings,
                                           std::vector<int>* local_index);
  // Q repeated along the diagonal, once per sighting.
  Eigen::MatrixXd stacked_sensor_cov(std::size_t sightings) const;

  // state_.update(idx, H, S, nu) through the innovation gate of setup_.innovation_gate.probability:
  // the sightings that fail it are dropped by taking the row/column subset of H,
  // S and nu. With the gate off this is exactly state_.update(idx, H, S, nu).
  Status gated_update(const std::vector<int>& idx, const Eigen::MatrixXd& H,
                      const Eigen::MatrixXd& S, const Eigen::VectorXd& nu,
                      const std::vector<PairedSighting>& sightings);

  EstimatorSetup setup_;
  GaussianState state_;
  // Known-map localization with setup.consider on: the Schmidt consider block (predict
  // after each prediction, augment H and S before gated_update, which commits it).
  std::unique_ptr<ConsiderBlock> consider_;
  // consider_->augment over the sightings; a failure names the step.
  Status augment_for_consider(const std::vector<PairedSighting>& sightings, Eigen::MatrixXd* H,
                              Eigen::MatrixXd* S);

 private:
  // A landmark to start from sighting `index` of the scan, with this id.
  struct NewLandmark {
    std::size_t index = 0;
    int id = 0;
  };
  // Nearest neighbour or JCBB over the landmarks near the estimate: fills the
  // sightings to correct with, the landmarks to start (SLAM) and last_association_.
  // Also counts the scan's evidence for each mapped landmark (association.prune_misses)
  // and lists those that fail the existence test in *to_remove.
  void associate_scan(const Scan& scan, std::vector<PairedSighting>* sightings,
                      std::vector<NewLandmark>* new_landmarks, std::vector<int>* to_remove);
  // Marginalizes these landmarks out of the state and forgets their bookkeeping.
  Status remove_landmarks(const std::vector<int>& ids);
  // Marginalizes out the tentative landmarks whose window closed unconfirmed.
  Status expire_tentative();
  // After association: the sightings paired with a tentative landmark count towards its
  // confirmation (and are marked tentative, or new on the confirming one); the landmarks to
  // start become tentative.
  void mark_tentative(const std::vector<NewLandmark>& new_landmarks);
  // Takes the tentative landmarks out of *to_remove (pruned before confirmation: they
  // expire instead) into *expiring.
  void split_tentative(std::vector<int>* to_remove, std::vector<int>* expiring) const;
  Status drop_tentative(const std::vector<int>& ids);
  // Marginalizes these landmarks out of the state, keeping the gate's per-slot counters, and
  // forgets their sighting and miss counts and signatures.
  Status remove_from_state(const std::vector<int>& ids);
  LandmarkEstimate estimate_at(int slot) const;

  std::unordered_map<int, Eigen::Vector2d> known_map_;
  std::vector<SightingAssociation> last_association_;
  Innovation last_innovation_;
  std::unordered_map<int, int> signature_of_;  // SLAM, own ids: the founding sighting's class
  int next_own_id_ = 1;                        // ids of landmarks started by association
  std::unordered_map<int, int> sighting_count_;
  std::unordered_map<int, int> unseen_in_view_;  // pruning: scans in view, nothing paired
  std::vector<int> removed_ids_;
  int rejected_in_row_ = 0;  // gated-out sightings since the last accepted one
  std::unordered_map<int, int> rejected_in_row_by_slot_;  // the same per mapped landmark
  double reopen_inflation_ = 1.0;  // pose covariance factor applied before a reopened scan
  bool inflated_for_reopen_ = false;
  int reopens_in_row_ = 0;  // reopened scans with no sighting passing the gate since
  int gated_out_count_ = 0;
  // Tentative landmarks (setup.provisional), in the state from their first sighting so that
  // every sighting updates pose and landmark jointly, as without the list; by id.
  struct Tentative {
    double first_seen_s = 0.0;  // on clock_s_
    int sightings = 1;          // paired so far, the founding one included
  };
  std::unordered_map<int, Tentative> tentative_;
  int tentative_started_ = 0;
  int tentative_confirmed_ = 0;
  int tentative_expired_ = 0;
  double clock_s_ = 0.0;  // the sum of the predictions' dt
};

}  // namespace slamlab
