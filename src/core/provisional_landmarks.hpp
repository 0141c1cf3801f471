#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "core/association_params.hpp"
#include "core/provisional_params.hpp"
#include "core/types.hpp"

namespace slamlab {

// One sighting of a tentative landmark held outside the estimate (FastSLAM; the Gaussian
// filters keep theirs in the state): what the sensor measured, and the pose it was seen from
// in the frame the estimator replays it in (FastSLAM: the particle's own pose).
struct ProvisionalSighting {
  Eigen::Vector2d z = Eigen::Vector2d::Zero();  // (range_m, bearing_rad)
  Pose2 frame_pose = Pose2::Zero();
  // FastSLAM 2.0: the motion prediction's covariance the pose was drawn with, which its
  // weights count in.
  Eigen::Matrix3d frame_cov = Eigen::Matrix3d::Zero();
};

struct ProvisionalLandmark {
  int id = 0;  // the id it takes in the state on entry
  int signature = 0;
  double first_seen_s = 0.0;  // on the estimator's clock (the sum of its predictions' dt)
  // Position in the sightings' frame, fused from their inverse sensor model with the sensor
  // noise alone: what pairing gates on. Within the short window the frame drifts by the
  // motion noise of a few steps, far less than the sensor noise, whereas the pose estimate's
  // own uncertainty, shared by every sighting, would widen the gate until clutter passes.
  Eigen::Vector2d mean_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov_m2 = Eigen::Matrix2d::Zero();
  // The last sighting's position from the world pose estimate: what the pictures show.
  Eigen::Vector2d world_m = Eigen::Vector2d::Zero();
  std::vector<ProvisionalSighting> sightings;  // in the order seen, the founding one first
};

// A sighting offered to the list.
struct ProvisionalOffer {
  Eigen::Vector2d z = Eigen::Vector2d::Zero();
  Pose2 frame_pose = Pose2::Zero();  // see ProvisionalSighting
  Pose2 world_pose = Pose2::Zero();  // the pose estimate (the same for FastSLAM)
  int signature = 0;
  int sensor_id = 0;  // paired by this alone with known identities
  Eigen::Matrix3d frame_cov = Eigen::Matrix3d::Zero();  // see ProvisionalSighting
};

// What the list made of one offered sighting.
struct ProvisionalOutcome {
  enum class Kind { kStarted, kPaired, kConfirmed, kIgnored };
  Kind kind = Kind::kIgnored;
  int id = -1;  // the tentative landmark's id (kIgnored: -1)
};

// The fixed rules of one estimator's list.
struct ProvisionalRules {
  ProvisionalParams params;
  bool by_identity = false;      // known identities: pair by the sensor's id
  double pairing_gate_d2 = 0.0;  // chi-square(2) quantile of the association's pairing gate
  bool use_signature = true;
  Eigen::Matrix2d sensor_cov = Eigen::Matrix2d::Zero();  // Q

  ProvisionalRules() = default;
  ProvisionalRules(const ProvisionalParams& provisional, const AssociationParams& association,
                   const Eigen::Matrix2d& sensor_cov);
};

// One estimator's (or one particle's) tentative landmarks, and what became of them. A value:
// a FastSLAM particle copies its list with it when resampled.
class ProvisionalList {
 public:
  // Forgets the landmarks whose window closed before now_s unconfirmed; returns their ids.
  std::vector<int> expire(const ProvisionalRules& rules, double now_s);

  // The unpaired sightings of one scan. Each pairs with at most one tentative landmark and
  // each landmark with at most one of them (nearest first by the Mahalanobis distance of the
  // two positions in the sightings' frame, within the pairing gate; with known identities by
  // id); the others start one with id new_id(offer index). A landmark that reaches
  // confirm_sightings leaves the list into *confirmed, in the order of the offers. One
  // outcome per offer.
  std::vector<ProvisionalOutcome> observe(const ProvisionalRules& rules, double now_s,
                                          const std::vector<ProvisionalOffer>& offers,
                                          const std::function<int(std::size_t)>& new_id,
                                          std::vector<ProvisionalLandmark>* confirmed);

  const std::vector<ProvisionalLandmark>& landmarks() const { return landmarks_; }
  // What the pictures show of them: world position, covariance in the sightings' frame and
  // sightings so far.
  std::vector<LandmarkEstimate> estimates() const;

  int started() const { return started_; }
  int confirmed() const { return confirmed_; }
  int expired() const { return expired_; }

 private:
  std::vector<ProvisionalLandmark> landmarks_;
  int started_ = 0;
  int confirmed_ = 0;
  int expired_ = 0;
};

// The sighting z taken from frame_pose, as it would read from `now` (both in the same
// frame): the inverse sensor model and the sensor model. Exactly z when the two poses are
// equal.
Eigen::Vector2d provisional_sighting_from(const ProvisionalSighting& s, const Pose2& now);

}  // namespace slamlab
