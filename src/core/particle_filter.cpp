#include "core/particle_filter.hpp"

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"
#include "core/association.hpp"
#include "core/motion_model.hpp"
#include "core/particle_support.hpp"
#include "core/range_bearing.hpp"

namespace slamlab {

ParticleFilter::ParticleFilter(const EstimatorSetup& setup)
    : setup_(setup),
      rng_(setup.random_seed, 0),
      control_sqrt_(psd_sqrt(setup.noise.control_cov)),
      process_sqrt_(psd_sqrt(setup.noise.process_cov)) {
  if (setup.problem == Problem::kLocalization) map_ = setup.known_map;
  log_p0_ = gate_log_density(setup.noise.sensor_cov, setup.association.new_landmark_probability);
  for (std::size_t i = 0; i < map_.size(); ++i) map_index_of_id_[map_[i].id] = static_cast<int>(i);
  poses_ = draw_initial_poses(setup, &rng_);
  set_uniform_weights(poses_.size(), &log_w_, &weights_);
  refresh_statistics();
}

Status ParticleFilter::predict(const Control& u, double dt_s) {
  if (resample_pending_) resample();
  // Sampled velocity motion model (Probabilistic Robotics Table 5.3 with the model of
  // docs/models.md, Motion, and additive R): the control noise goes through the model, R on top.
  for (Pose2& p : poses_) {
    const Eigen::Vector2d du = rng_.gaussian<2>(control_sqrt_);
    const Control noisy{u.v_mps + du(0), u.omega_radps + du(1)};
    p = setup_.motion->step(p, noisy, dt_s) + rng_.gaussian<3>(process_sqrt_);
    p(2) = wrap_angle(p(2));
    if (!p.allFinite()) return Status::failure("pf prediction produced a non-finite particle");
  }
  refresh_statistics();
  return Status::ok();
}

void ParticleFilter::score(const Scan& scan, std::vector<double>* log_likelihood) {
  log_likelihood->assign(poses_.size(), 0.0);
  const Eigen::Matrix2d& Q = setup_.noise.sensor_cov;
  // map_of_z[i][j]: the map index particle i pairs sighting j with, or -1.
  std::vector<std::vector<int>> map_of_z;
  if (setup_.association.method == AssociationMethod::kKnown || map_.empty()) {
    std::vector<int> shared(scan.size(), -1);
    for (std::size_t j = 0; j < scan.size(); ++j) {
      // Not on the map (or no map): nothing to weigh with, the same for every particle.
      if (auto it = map_index_of_id_.find(scan[j].landmark_id); it != map_index_of_id_.end()) {
        shared[j] = it->second;
      }
    }
    map_of_z.assign(1, shared);
  } else {
    // Per-particle association against the known map (exact landmarks: offset -1, P zero,
    // the particle's pose taken as known).
    map_of_z.resize(poses_.size());
    AssociationInput input;
    input.sensor_cov = Q;
    for (const Sighting& o : scan) {
      input.z.emplace_back(o.range_m, o.bearing_rad);
      input.z_signature.push_back(o.signature);
    }
    const double reach_m = setup_.association.candidate_range_m;
    std::vector<int> index_of_candidate;
    for (std::size_t i = 0; i < poses_.size(); ++i) {
      input.candidates.clear();
      index_of_candidate.clear();
      for (std::size_t k = 0; k < map_.size(); ++k) {
        AssociationInput::Candidate c;
        c.z_hat = observe_landmark(poses_[i], Eigen::Vector2d(map_[k].x_m, map_[k].y_m), &c.H_pose);
        if (reach_m > 0.0 && c.z_hat(0) > reach_m) continue;
        c.id = map_[k].id;
        c.signature = map_[k].signature;
        input.candidates.push_back(c);
        index_of_candidate.push_back(static_cast<int>(k));
      }
      const AssociationResult result = associate(setup_.association, input);
      map_of_z[i].assign(scan.size(), -1);
      for (std::size_t j = 0; j < scan.size(); ++j) {
        const int c = result.candidate_of_z[j];
        if (c >= 0) map_of_z[i][j] = index_of_candidate[static_cast<std::size_t>(c)];
      }
    }
  }
  const bool per_particle = map_of_z.size() > 1;
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const std::vector<int>& pairs = map_of_z[per_particle ? i : 0];
    for (std::size_t j = 0; j < scan.size(); ++j) {
      if (pairs[j] < 0) {
        // Left out by this particle's association: weighed as an outlier of density p0 so
        // that particles that pair it and those that do not share one scale.
        if (per_particle) (*log_likelihood)[i] += log_p0_;
        continue;
      }
      const Landmark& l = map_[static_cast<std::size_t>(pairs[j])];
      const Eigen::Vector2d z_hat = observe_landmark(poses_[i], Eigen::Vector2d(l.x_m, l.y_m));
      const Eigen::Vector2d nu(scan[j].range_m - z_hat(0),
                               angle_diff(scan[j].bearing_rad, z_hat(1)));
      (*log_likelihood)[i] += gaussian_log_density(nu, Q);
    }
  }
  decisions_ = std::move(map_of_z);
}

void ParticleFilter::fill_association(std::size_t best) {
  const std::vector<int>& pairs = decisions_[decisions_.size() > 1 ? best : 0];
  association_.clear();
  for (int k : pairs) {
    if (k < 0)
      association_.push_back({SightingAssociation::Kind::kRejected, -1});
    else
      association_.push_back(
          {SightingAssociation::Kind::kMatched, map_[static_cast<std::size_t>(k)].id});
  }
}

Status ParticleFilter::update(const Scan& scan) {
  if (scan.empty()) {
    association_.clear();
    return Status::ok();
  }
  if (resample_pending_) resample();  // two updates in a row
  std::vector<double> log_likelihood;
  score(scan, &log_likelihood);
  std::vector<double> log_w(poses_.size());
  for (std::size_t i = 0; i < poses_.size(); ++i) log_w[i] = log_w_[i] + log_likelihood[i];
  std::vector<double> weights;
  if (!normalize_log_weights(&log_w, &weights)) {
    // Every particle found the scan impossible (non-finite sightings, say): keep the weights
    // rather than divide by zero; counted so callers and tests can see it.
    ++weight_recoveries_;
    fill_association(0);
    return Status::ok();
  }
  log_w_ = std::move(log_w);
  weights_ = std::move(weights);
  fill_association(static_cast<std::size_t>(std::max_element(weights_.begin(), weights_.end()) -
                                            weights_.begin()));
  refresh_statistics();
  // Resampled at the next step, not now: the weighted particles represent this posterior
  // better than their resampled copies (which add noise and, right after resampling, can all
  // be one particle with a zero spread), so the mean, covariance and samples read now are
  // those of the weighted set.
  resample_pending_ = ::slamlab::effective_sample_size(weights_) <
                      setup_.particles.resample_threshold * static_cast<double>(poses_.size());
  return Status::ok();
}

void ParticleFilter::resample() {
  resample_pending_ = false;
  resample_particles(&poses_, &log_w_, &weights_, &rng_);
  ++resample_count_;
}

std::vector<PoseSample> ParticleFilter::pose_samples() const {
  std::vector<PoseSample> out(poses_.size());
  for (std::size_t i = 0; i < poses_.size(); ++i) out[i] = {poses_[i], weights_[i]};
  return out;
}

double ParticleFilter::effective_sample_size() const {
  return ::slamlab::effective_sample_size(weights_);
}

void ParticleFilter::refresh_statistics() {
  weighted_pose_statistics(poses_, weights_, &mean_, &cov_);
}

}  // namespace slamlab
