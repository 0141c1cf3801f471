#pragma once

#include <unordered_map>
#include <vector>

#include "core/estimator.hpp"
#include "core/random.hpp"

namespace slamlab {

// Monte Carlo localization with a known map (Probabilistic Robotics, Table 8.2, with the
// sampled velocity model of docs/models.md, Motion, and the range-bearing likelihood): each
// particle moves by the commanded control plus a draw of the control noise M, then by a draw
// of the additive process noise R; an update multiplies its weight by N(z - h(x, m); 0, Q)
// for every sighting of a map landmark (bearing innovation wrapped). Weights are kept as
// logarithms and normalized by log-sum-exp, so likelihoods that would all underflow as plain
// numbers still give normalized, finite weights. Low-variance resampling when the effective
// sample size falls below particles.resample_threshold * particles.count, done at the start
// of the next step, so that what is read after an update (mean, covariance, samples) is the
// weighted set.
//
// Identities: association.method kKnown trusts them (sightings of ids not on the map are
// left out); kNearest and kJcbb pair each particle's sightings with the map by associate(),
// the particle's pose taken as exact (P = 0), and an unpaired sighting weighs p0, the density
// of N(0, Q) on the boundary of the new-landmark gate (gate_log_density).
//
// In a SLAM setup (no known map) the filter only samples the motion: a Monte Carlo dead
// reckoning. The scenario loader refuses that combination; make_estimator does not.
class ParticleFilter final : public Estimator {
 public:
  explicit ParticleFilter(const EstimatorSetup& setup);

  std::string name() const override { return "pf"; }
  Status predict(const Control& u, double dt_s) override;
  Status update(const Scan& scan) override;

  Pose2 pose_mean() const override { return mean_; }
  Eigen::Matrix3d pose_covariance() const override { return cov_; }
  std::vector<LandmarkEstimate> landmarks() const override { return {}; }
  int landmark_count() const override { return 0; }
  std::vector<PoseSample> pose_samples() const override;
  std::vector<SightingAssociation> last_association() const override { return association_; }

  // Updates in which no particle had a finite likelihood (for instance a non-finite
  // sighting): the weights were kept as they were, and this count went up.
  int weight_recoveries() const { return weight_recoveries_; }
  int resample_count() const { return resample_count_; }
  double effective_sample_size() const;

 private:
  // The log likelihood of the scan for every particle; keeps the pairings in decisions_.
  void score(const Scan& scan, std::vector<double>* log_likelihood);
  // association_ from the decisions of particle `best`.
  void fill_association(std::size_t best);
  void refresh_statistics();
  void resample();

  EstimatorSetup setup_;
  RandomStream rng_;
  Eigen::Matrix2d control_sqrt_;
  Eigen::Matrix3d process_sqrt_;
  std::vector<Landmark> map_;
  std::unordered_map<int, int> map_index_of_id_;
  std::vector<Pose2> poses_;
  std::vector<double> log_w_;    // normalized
  std::vector<double> weights_;  // exp(log_w_)
  Pose2 mean_ = Pose2::Zero();
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();
  double log_p0_ = 0.0;
  // Map index of each sighting of the last scan, per particle (one shared row with known
  // identities), -1 where left out.
  std::vector<std::vector<int>> decisions_;
  std::vector<SightingAssociation> association_;
  int weight_recoveries_ = 0;
  int resample_count_ = 0;
  bool resample_pending_ = false;  // decided by the last update, done by the next step
};

}  // namespace slamlab
