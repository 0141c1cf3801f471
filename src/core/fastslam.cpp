#include "core/fastslam.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/angles.hpp"
#include "core/association.hpp"
#include "core/motion_model.hpp"
#include "core/particle_support.hpp"
#include "core/range_bearing.hpp"

namespace slamlab {

namespace {

constexpr double kMinusInf = -std::numeric_limits<double>::infinity();

Eigen::Matrix2d symmetric(const Eigen::Matrix2d& m) { return 0.5 * (m + m.transpose()); }

// Square root for sampling: Cholesky when it works (the common, positive definite case),
// the eigen decomposition otherwise (singular, for example zero noise).
Eigen::Matrix3d sampling_sqrt(const Eigen::Matrix3d& cov) {
  Eigen::LLT<Eigen::Matrix3d> llt(cov);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  return psd_sqrt(cov);
}

// The innovation of z from pose against a landmark mean, with the Jacobians.
Eigen::Vector2d innovation(const Pose2& pose, const Eigen::Vector2d& landmark, const Sighting& o,
                           Eigen::Matrix<double, 2, 3>* H_pose, Eigen::Matrix2d* H_landmark) {
  const Eigen::Vector2d z_hat = observe_landmark(pose, landmark, H_pose, H_landmark);
  return Eigen::Vector2d(o.range_m - z_hat(0), angle_diff(o.bearing_rad, z_hat(1)));
}

}  // namespace

Fastslam2Proposal fastslam2_proposal(const Pose2& predicted, const Eigen::Matrix3d& motion_cov,
                                     const std::vector<Eigen::Matrix2d>& landmark_cov,
                                     const Eigen::Matrix2d& sensor_cov,
                                     const LinearizedSighting& linearize) {
  Fastslam2Proposal out;
  out.mean = predicted;
  out.cov = motion_cov;
  for (std::size_t i = 0; i < landmark_cov.size(); ++i) {
    Eigen::Vector2d nu;
    Eigen::Matrix<double, 2, 3> H_pose;
    Eigen::Matrix2d H_landmark;
    linearize(out.mean, static_cast<int>(i), &nu, &H_pose, &H_landmark);
    const Eigen::Matrix2d S_m = H_landmark * landmark_cov[i] * H_landmark.transpose() + sensor_cov;
    // The known source of bugs: the weight's innovation covariance includes the pose part.
    const Eigen::Matrix2d S = symmetric(H_pose * out.cov * H_pose.transpose() + S_m);
    const double log_density = gaussian_log_density(nu, S);
    Eigen::LLT<Eigen::Matrix2d> llt(S);
    if (!std::isfinite(log_density) || llt.info() != Eigen::Success) {
      out.ok = false;
      out.log_weight = kMinusInf;
      return out;
    }
    out.log_weight += log_density;
    // K = Sigma_x G_x^T S^-1: by the matrix inversion lemma the same update as the information
    // form [G_x^T S_m^-1 G_x + Sigma_x^-1]^-1 of Probabilistic Robotics Table 13.3.
    const Eigen::Matrix<double, 3, 2> K = llt.solve(H_pose * out.cov).transpose();
    out.mean += K * nu;
    out.mean(2) = wrap_angle(out.mean(2));
    out.cov -= K * S * K.transpose();
    out.cov = 0.5 * (out.cov + out.cov.transpose());
  }
  return out;
}

FastSlam::FastSlam(const EstimatorSetup& setup, Version version)
    : setup_(setup),
      version_(version),
      rng_(setup.random_seed, version == Version::k1 ? 1 : 2),
      control_sqrt_(psd_sqrt(setup.noise.control_cov)),
      process_sqrt_(psd_sqrt(setup.noise.process_cov)) {
  const bool known = setup.association.method == AssociationMethod::kKnown;
  log_p0_ = gate_log_density(setup.noise.sensor_cov,
                             known ? 0.9999 : setup.association.new_landmark_probability);

  // Cells as wide as the candidate reach: the candidates lie in the 3 x 3 cells around the
  // pose. Off (a pass over the map) when every landmark is a candidate.
  const LandmarkGrid empty_grid(known ? 0.0 : setup.association.candidate_range_m);
  for (const Pose2& pose : draw_initial_poses(setup, &rng_)) {
    Particle p;
    p.pose = pose;
    p.grid = empty_grid;
    particles_.push_back(std::move(p));
  }
  set_uniform_weights(particles_.size(), &log_w_, &weights_);
  refresh_statistics();
}

Status FastSlam::predict(const Control& u, double dt_s) {
  if (resample_pending_) resample();
  clock_s_ += dt_s;
  for (Particle& p : particles_) {
    p.pending = false;  // an unresolved earlier prediction keeps its draw
    if (version_ == Version::k1) {
      const Eigen::Vector2d du = rng_.gaussian<2>(control_sqrt_);
      const Control noisy{u.v_mps + du(0), u.omega_radps + du(1)};
      p.pose = setup_.motion->step(p.pose, noisy, dt_s) + rng_.gaussian<3>(process_sqrt_);
    } else {
      // The linearized motion prediction N(g(x, u), J_f_u M J_f_u^T + R) that the update refines;
      // until then the particle holds a draw from it.
      Eigen::Matrix3d J_f_pose;
      Eigen::Matrix<double, 3, 2> J_f_u;
      p.predicted = setup_.motion->step(p.pose, u, dt_s, &J_f_pose, &J_f_u);
      p.motion_cov =
          J_f_u * setup_.noise.control_cov * J_f_u.transpose() + setup_.noise.process_cov;
      p.pose = p.predicted + rng_.gaussian<3>(sampling_sqrt(p.motion_cov));
      p.pending = true;
    }
    p.pose(2) = wrap_angle(p.pose(2));
    if (!p.pose.allFinite())
      return Status::failure(name() + " prediction produced a non-finite particle");
  }
  refresh_statistics();
  return Status::ok();
}

namespace {

bool finite_sighting(const Sighting& o) {
  return std::isfinite(o.range_m) && std::isfinite(o.bearing_rad);
}

}  // namespace

std::vector<FastSlam::Decision> FastSlam::decide(const Particle& p, const Scan& scan) const {
  std::vector<Decision> decisions(scan.size());
  if (setup_.association.method == AssociationMethod::kKnown) {
    // Known identities: the same decisions for every particle.
    std::vector<int> starting;
    for (std::size_t j = 0; j < scan.size(); ++j) {
      const int id = scan[j].landmark_id;
      if (auto it = slot_of_id_.find(id); it != slot_of_id_.end()) {
        decisions[j].slot = it->second;
      } else if (finite_sighting(scan[j]) &&
                 std::find(starting.begin(), starting.end(), id) == starting.end()) {
        // Started from its first sighting only; a second one in the same scan is left out.
        // A non-finite sighting starts nothing (it would put a landmark at NaN).
        starting.push_back(id);
        decisions[j].start = true;
      }
    }
    return decisions;
  }
  // Per-particle association (Montemerlo et al. 2003, section 4): this particle's landmarks
  // as candidates, linearized at its pose; FastSLAM 2.0 before sampling uses the motion
  // prediction and its covariance, so the gates account for the pose uncertainty.
  const bool pending = version_ == Version::k2 && p.pending;
  const Pose2& at = pending ? p.predicted : p.pose;
  AssociationInput input;
  input.sensor_cov = setup_.noise.sensor_cov;
  for (const Sighting& o : scan) {
    input.z.emplace_back(o.range_m, o.bearing_rad);
    input.z_signature.push_back(o.signature);
  }
  std::vector<int> slot_of_candidate;
  std::vector<Eigen::Matrix2d> covs;
  const double reach_m = setup_.association.candidate_range_m;
  const auto offer = [&](int slot, const ParticleLandmark& l) {
    if (l.removed) return;  // pruned: a tombstone keeps the slot, not the landmark
    AssociationInput::Candidate c;
    c.z_hat = observe_landmark(at, l.mean_m, &c.H_pose, &c.H_landmark);
    if (reach_m > 0.0 && c.z_hat(0) > reach_m) return;
    c.id = l.id;
    c.signature = l.signature;
    c.offset = 3 + 2 * static_cast<int>(covs.size());
    covs.push_back(l.cov_m2);
    slot_of_candidate.push_back(slot);
    input.candidates.push_back(c);
  };
  if (p.grid.enabled() && !full_candidate_pass_) {
    // A superset of the landmarks within reach, in slot order like the pass over the map,
    // so associate() sees the same candidates in the same order.
    std::vector<int> nearby;
    p.grid.query(at.head<2>(), reach_m, &nearby);
    for (int slot : nearby) offer(slot, p.map.at(slot));
  } else {
    p.map.for_each(offer);
  }
  const auto dim = static_cast<Eigen::Index>(3 + 2 * covs.size());
  input.P = Eigen::MatrixXd::Zero(dim, dim);
  if (pending) input.P.topLeftCorner<3, 3>() = p.motion_cov;
  for (std::size_t k = 0; k < covs.size(); ++k) {
    input.P.block<2, 2>(static_cast<Eigen::Index>(3 + 2 * k),
                        static_cast<Eigen::Index>(3 + 2 * k)) = covs[k];
  }
  const AssociationResult result = associate(setup_.association, input);
  for (std::size_t j = 0; j < scan.size(); ++j) {
    const int c = result.candidate_of_z[j];
    if (c >= 0) decisions[j].slot = slot_of_candidate[static_cast<std::size_t>(c)];
    decisions[j].start = c < 0 && result.starts_landmark[j] && finite_sighting(scan[j]);
  }
  return decisions;
}

double FastSlam::update_particle(Particle* p, const Scan& scan,
                                 const std::vector<Decision>& decisions, std::vector<Held>* held) {
  const Eigen::Matrix2d& Q = setup_.noise.sensor_cov;
  const bool known = setup_.association.method == AssociationMethod::kKnown;
  std::vector<std::size_t> matched;
  for (std::size_t j = 0; j < scan.size(); ++j) {
    if (decisions[j].slot >= 0) matched.push_back(j);
  }
  double log_weight = 0.0;
  if (version_ == Version::k2 && p->pending) {
    p->pending = false;
    if (!matched.empty()) {
      std::vector<Eigen::Matrix2d> landmark_cov;
      std::vector<Eigen::Vector2d> landmark_mean;
      for (std::size_t j : matched) {
        const ParticleLandmark& l = p->map.at(decisions[j].slot);
        landmark_cov.push_back(l.cov_m2);
        landmark_mean.push_back(l.mean_m);
      }
      const Fastslam2Proposal proposal = fastslam2_proposal(
          p->predicted, p->motion_cov, landmark_cov, Q,
          [&](const Pose2& x, int i, Eigen::Vector2d* nu, Eigen::Matrix<double, 2, 3>* H_pose,
              Eigen::Matrix2d* H_landmark) {
            *nu = innovation(x, landmark_mean[static_cast<std::size_t>(i)],
                             scan[matched[static_cast<std::size_t>(i)]], H_pose, H_landmark);
          });
      log_weight = proposal.log_weight;  // -inf when !ok: the draw from the prediction stays
      if (proposal.ok) {
        p->pose = proposal.mean + rng_.gaussian<3>(sampling_sqrt(proposal.cov));
        p->pose(2) = wrap_angle(p->pose(2));
      }
    }
  }
  // The landmark EKFs at the particle's pose (Probabilistic Robotics Table 13.1 lines 13-18);
  // FastSLAM 1.0 weighs by each sighting's likelihood with S = H_m Sigma H_m^T + Q.
  // An impossible particle (weight zero) still gets its new landmarks below: with known
  // identities every particle must keep the same slots.
  for (std::size_t j : matched) {
    if (!std::isfinite(log_weight)) break;
    const int slot = decisions[j].slot;
    ParticleLandmark l = p->map.at(slot);
    Eigen::Matrix2d H;
    const Eigen::Vector2d nu = innovation(p->pose, l.mean_m, scan[j], nullptr, &H);
    const Eigen::Matrix2d S = symmetric(H * l.cov_m2 * H.transpose() + Q);
    if (version_ == Version::k1) log_weight += gaussian_log_density(nu, S);
    Eigen::LLT<Eigen::Matrix2d> llt(S);
    if (llt.info() != Eigen::Success) {
      log_weight = kMinusInf;
      break;
    }
    const Eigen::Matrix2d K = llt.solve(H * l.cov_m2).transpose();
    const Eigen::Vector2d filed_at_m = l.mean_m;
    l.mean_m += K * nu;
    l.cov_m2 = symmetric(l.cov_m2 - K * S * K.transpose());
    ++l.observations;
    p->map.set(slot, l);
    p->grid.move(slot, filed_at_m, l.mean_m);
  }
  held->assign(scan.size(), Held::kNone);
  if (setup_.provisional.enabled()) confirm_tentative(p, decisions, held);
  if (!known) prune(p, decisions);  // before new landmarks, which have not had a chance yet
  for (std::size_t j = 0; j < scan.size(); ++j) {
    const Decision& d = decisions[j];
    if (d.start) {
      ParticleLandmark l;
      l.id = new_landmark_id(scan[j], j);
      l.signature = scan[j].signature;
      start_landmark(p, l, p->pose, Eigen::Vector2d(scan[j].range_m, scan[j].bearing_rad));
      if (setup_.provisional.enabled()) (*held)[j] = Held::kStarted;
      log_weight += log_p0_;
    } else if (d.slot < 0 && !known) {
      log_weight += log_p0_;  // left out: weighed as an outlier of density p0
    }
  }
  return log_weight;
}

void FastSlam::start_landmark(Particle* p, ParticleLandmark l, const Pose2& pose,
                              const Eigen::Vector2d& z) const {
  // The pose is known per particle, so only Q maps through J_m_z.
  Eigen::Matrix2d J_m_z;
  l.mean_m = landmark_from_sighting(pose, z, nullptr, &J_m_z);
  l.cov_m2 = symmetric(J_m_z * setup_.noise.sensor_cov * J_m_z.transpose());
  l.observations = 1;
  l.tentative = setup_.provisional.enabled();
  if (l.tentative) p->tentative.push_back(Particle::Tentative{p->map.size(), clock_s_, 1});
  p->grid.insert(p->map.size(), l.mean_m);
  p->map.push_back(l);
}

void FastSlam::confirm_tentative(Particle* p, const std::vector<Decision>& decisions,
                                 std::vector<Held>* held) const {
  if (p->tentative.empty()) return;
  const int needed = setup_.provisional.confirm_sightings;
  for (std::size_t j = 0; j < decisions.size(); ++j) {
    const int slot = decisions[j].slot;
    if (slot < 0) continue;
    const auto t = p->tentative_at(slot);
    if (t == p->tentative.end()) continue;
    // Pairings counted, not the landmark's observations: an impossible particle's update
    // stops early, and with known identities every particle must confirm at the same scan.
    if (++t->sightings < needed) {
      (*held)[j] = Held::kPaired;
      continue;
    }
    (*held)[j] = Held::kConfirmed;
    ParticleLandmark l = p->map.at(slot);
    l.tentative = false;
    p->map.set(slot, l);
    p->tentative.erase(t);
    ++p->tentative_confirmed;
  }
}

std::vector<int> FastSlam::expire_tentative(Particle* p) const {
  std::vector<int> slots;
  const double window_s = setup_.provisional.confirm_window_s;
  const auto closed = [&](const Particle::Tentative& t) {
    if (!(clock_s_ - t.first_seen_s > window_s)) return false;
    ParticleLandmark l = p->map.at(t.slot);
    l.removed = true;
    p->grid.remove(t.slot, l.mean_m);
    p->map.set(t.slot, l);
    ++p->expired;
    slots.push_back(t.slot);
    return true;
  };
  p->tentative.erase(std::remove_if(p->tentative.begin(), p->tentative.end(), closed),
                     p->tentative.end());
  return slots;
}

void FastSlam::forget_expired_ids(const std::vector<int>& slots) {
  for (int slot : slots) slot_of_id_.erase(id_of_slot_[static_cast<std::size_t>(slot)]);
}

void FastSlam::prune(Particle* p, const std::vector<Decision>& decisions) const {
  const int misses = setup_.association.prune_misses;
  const double reach_m = setup_.association.sensor_range_m;
  if (misses <= 0 || !(reach_m > 0.0)) return;
  std::vector<char> paired(static_cast<std::size_t>(p->map.size()), 0);
  for (const Decision& d : decisions) {
    if (d.slot >= 0) paired[static_cast<std::size_t>(d.slot)] = 1;
  }
  std::vector<int> near;  // a superset of the landmarks within reach
  if (p->grid.enabled()) {
    p->grid.query(p->pose.head<2>(), reach_m, &near);
  } else {
    p->map.for_each([&](int slot, const ParticleLandmark&) { near.push_back(slot); });
  }
  const Eigen::Matrix2d& Q = setup_.noise.sensor_cov;
  for (int slot : near) {
    const ParticleLandmark& l = p->map.at(slot);
    if (l.removed || paired[static_cast<std::size_t>(slot)]) continue;
    // The range's variance with the spread of the particles' poses (cov_, as of the
    // prediction): a particle's pose is one hypothesis, and the sensor saw from the true one.
    Eigen::Matrix<double, 2, 3> J_z_pose;
    Eigen::Matrix2d J_z_landmark;
    const Eigen::Vector2d z_hat = observe_landmark(p->pose, l.mean_m, &J_z_pose, &J_z_landmark);
    const Eigen::Matrix2d var = J_z_pose * cov_ * J_z_pose.transpose() +
                                J_z_landmark * l.cov_m2 * J_z_landmark.transpose() + Q;
    if (!predicted_in_view(setup_.association, z_hat(0), var(0, 0), z_hat(1), var(1, 1))) {
      continue;
    }
    ParticleLandmark counted = l;
    ++counted.unseen_in_view;
    if (counted.unseen_in_view - counted.observations >= misses) {
      counted.removed = true;
      p->grid.remove(slot, l.mean_m);
      if (counted.tentative) {
        ++p->expired;
        p->tentative.erase(p->tentative_at(slot));
      } else {
        ++p->removed;
      }
    }
    p->map.set(slot, counted);
  }
}

std::vector<int> FastSlam::removed_landmarks() const {
  std::vector<int> out;
  if (best().removed == 0) return out;  // the common case
  best().map.for_each([&](int, const ParticleLandmark& l) {
    if (l.removed && !l.tentative) out.push_back(l.id);  // pruned, not expired
  });
  return out;
}

Status FastSlam::update(const Scan& scan) {
  const bool known = setup_.association.method == AssociationMethod::kKnown;
  if (setup_.provisional.enabled()) {
    // Before association, as the Gaussian filters do: an expired landmark is no candidate.
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      const std::vector<int> expired = expire_tentative(&particles_[i]);
      if (known && i == 0) forget_expired_ids(expired);
    }
  }
  if (scan.empty()) {
    for (Particle& p : particles_) p.pending = false;
    association_.clear();
    return Status::ok();
  }
  if (resample_pending_) resample();  // two updates in a row
  const std::vector<Decision> shared =
      known ? decide(particles_.front(), scan) : std::vector<Decision>{};
  std::vector<std::vector<Decision>> own(known ? 0 : particles_.size());
  std::vector<std::vector<Held>> held(particles_.size());
  std::vector<double> log_w(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (!known) own[i] = decide(particles_[i], scan);
    log_w[i] = log_w_[i] + update_particle(&particles_[i], scan, known ? shared : own[i], &held[i]);
  }
  for (std::size_t j = 0; j < shared.size(); ++j) {
    if (!shared[j].start) continue;
    slot_of_id_[scan[j].landmark_id] = static_cast<int>(id_of_slot_.size());
    id_of_slot_.push_back(scan[j].landmark_id);
  }
  std::vector<double> weights;
  if (!normalize_log_weights(&log_w, &weights)) {
    ++weight_recoveries_;  // no particle explains the scan: keep the weights
  } else {
    log_w_ = std::move(log_w);
    weights_ = std::move(weights);
  }
  best_ = static_cast<int>(std::max_element(weights_.begin(), weights_.end()) - weights_.begin());
  association_.clear();
  const std::vector<Decision>& chosen_decisions =
      known ? shared : own[static_cast<std::size_t>(best_)];
  const std::vector<Held>& best_held = held[static_cast<std::size_t>(best_)];
  for (std::size_t j = 0; j < scan.size(); ++j) {
    association_.push_back(
        to_association(best(), new_landmark_id(scan[j], j), chosen_decisions[j], best_held[j]));
  }
  sightings_fed_ += static_cast<int>(scan.size());

  refresh_statistics();
  // Resampled at the next step (as pf): what is read now is the weighted set.
  resample_pending_ = effective_sample_size(weights_) <
                      setup_.particles.resample_threshold * static_cast<double>(particles_.size());
  return Status::ok();
}

void FastSlam::resample() {
  resample_pending_ = false;
  // Copying a particle shares its map: O(1).
  const std::vector<int> chosen = resample_particles(&particles_, &log_w_, &weights_, &rng_);
  const auto first_copy = std::find(chosen.begin(), chosen.end(), best_);
  best_ = first_copy == chosen.end() ? 0 : static_cast<int>(first_copy - chosen.begin());
  ++resample_count_;
}

SightingAssociation FastSlam::to_association(const Particle& p, int new_id, const Decision& d,
                                             Held held) const {
  using Kind = SightingAssociation::Kind;
  if (d.slot >= 0) {
    const int id = p.map.at(d.slot).id;
    if (held == Held::kPaired) return {Kind::kProvisional, id};
    if (held == Held::kConfirmed) return {Kind::kNewLandmark, id};  // it enters the map now
    return {Kind::kMatched, id};
  }
  if (d.start) return {held == Held::kStarted ? Kind::kProvisional : Kind::kNewLandmark, new_id};
  return {Kind::kRejected, -1};
}

int FastSlam::new_landmark_id(const Sighting& o, std::size_t j) const {
  if (setup_.association.method == AssociationMethod::kKnown) return o.landmark_id;
  return sightings_fed_ + static_cast<int>(j) + 1;
}

std::vector<LandmarkEstimate> FastSlam::provisional_landmarks() const {
  std::vector<LandmarkEstimate> out;
  for (const Particle::Tentative& t : best().tentative) {
    const ParticleLandmark& l = best().map.at(t.slot);
    out.push_back(LandmarkEstimate{l.id, l.mean_m, l.cov_m2, l.observations});
  }
  return out;
}

std::vector<LandmarkEstimate> FastSlam::landmarks() const {
  std::vector<LandmarkEstimate> out;
  const auto shown = [](const ParticleLandmark& l) { return !l.removed && !l.tentative; };
  if (setup_.association.method != AssociationMethod::kKnown) {
    best().map.for_each([&](int, const ParticleLandmark& l) {
      if (shown(l)) out.push_back(LandmarkEstimate{l.id, l.mean_m, l.cov_m2, l.observations});
    });
    return out;
  }
  // Two passes over every particle's tree in slot order (O(M N), no per-slot descent). Every
  // particle holds the same slots, tentative or expired alike.
  const int n = static_cast<int>(id_of_slot_.size());
  std::vector<int> index_of_slot(static_cast<std::size_t>(n), -1);
  best().map.for_each([&](int s, const ParticleLandmark& l) {
    if (s >= n || !shown(l)) return;
    index_of_slot[static_cast<std::size_t>(s)] = static_cast<int>(out.size());
    out.push_back(LandmarkEstimate{id_of_slot_[static_cast<std::size_t>(s)],
                                   Eigen::Vector2d::Zero(), Eigen::Matrix2d::Zero(),
                                   l.observations});
  });
  const auto estimate_at = [&](int s) -> LandmarkEstimate* {
    const int k = s < n ? index_of_slot[static_cast<std::size_t>(s)] : -1;
    return k < 0 ? nullptr : &out[static_cast<std::size_t>(k)];
  };
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    particles_[i].map.for_each([&](int s, const ParticleLandmark& l) {
      if (LandmarkEstimate* e = estimate_at(s)) e->mean_m += weights_[i] * l.mean_m;
    });
  }
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    particles_[i].map.for_each([&](int s, const ParticleLandmark& l) {
      LandmarkEstimate* e = estimate_at(s);
      if (!e) return;
      const Eigen::Vector2d d = l.mean_m - e->mean_m;
      e->cov_m2 += weights_[i] * (l.cov_m2 + d * d.transpose());
    });
  }
  for (LandmarkEstimate& e : out) e.cov_m2 = symmetric(e.cov_m2);
  return out;
}

int FastSlam::landmark_count() const {
  // Known identities have no pruning, and every particle the same tentative and expired slots.
  return best().map.size() - best().removed - best().expired -
         static_cast<int>(best().tentative.size());
}

std::vector<PoseSample> FastSlam::pose_samples() const {
  std::vector<PoseSample> out(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) out[i] = {particles_[i].pose, weights_[i]};
  return out;
}

void FastSlam::refresh_statistics() {
  std::vector<Pose2> poses(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) poses[i] = particles_[i].pose;
  weighted_pose_statistics(poses, weights_, &mean_, &cov_);
}

}  // namespace slamlab
