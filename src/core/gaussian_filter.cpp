#include "core/gaussian_filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

#include "core/angles.hpp"
#include "core/association.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"

namespace slamlab {

GaussianFilter::GaussianFilter(const EstimatorSetup& setup)
    : setup_(setup), state_(setup.initial_pose, setup.initial_cov) {
  if (setup.problem == Problem::kLocalization) {
    for (const Landmark& l : setup.known_map) known_map_[l.id] = Eigen::Vector2d(l.x_m, l.y_m);
    if (setup.consider.enabled()) {
      consider_ = std::make_unique<ConsiderBlock>(setup.consider, setup.known_map);
      const ConsiderParams& c = setup.consider;
      if (c.white_range_std_m > 0.0)
        setup_.noise.sensor_cov(0, 0) = c.white_range_std_m * c.white_range_std_m;
      if (c.white_bearing_std_rad > 0.0)
        setup_.noise.sensor_cov(1, 1) = c.white_bearing_std_rad * c.white_bearing_std_rad;
    }
  }
}

Status GaussianFilter::augment_for_consider(const std::vector<PairedSighting>& sightings,
                                            Eigen::MatrixXd* H, Eigen::MatrixXd* S) {
  std::vector<int> ids;
  for (const PairedSighting& s : sightings) ids.push_back(s.landmark_id);
  if (!consider_->augment(state_.pose(), state_.pose_cov(), ids, H, S))
    return Status::failure("consider update: the pose covariance is not positive definite");
  return Status::ok();
}

Status GaussianFilter::update(const Scan& scan) {
  using Kind = SightingAssociation::Kind;
  last_association_.assign(scan.size(), SightingAssociation{Kind::kRejected, -1});
  last_innovation_ = Innovation{};
  std::vector<PairedSighting> sightings;
  std::vector<NewLandmark> new_landmarks;
  std::unordered_set<int> starting;
  std::vector<int> to_remove;
  const bool tentative = setup_.problem == Problem::kSlam && setup_.provisional.enabled();
  if (tentative) {
    if (Status st = expire_tentative(); !st) return st;
  }
  if (setup_.association.method != AssociationMethod::kKnown) {
    // An empty scan is no evidence against a landmark (as in FastSlam::update): in a replay
    // most steps are control events without a laser scan, and counting them as misses would
    // prune every landmark between two scans.
    if (!scan.empty()) associate_scan(scan, &sightings, &new_landmarks, &to_remove);
  } else {
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const Sighting& o = scan[i];
      PairedSighting s;
      s.z = Eigen::Vector2d(o.range_m, o.bearing_rad);
      if (setup_.problem == Problem::kLocalization) {
        auto it = known_map_.find(o.landmark_id);
        if (it == known_map_.end()) continue;  // not on the map: nothing to correct with
        s.known_position_m = it->second;
        s.landmark_id = o.landmark_id;
      } else {
        s.slot = state_.slot_of(o.landmark_id);
        if (s.slot < 0) {
          // A landmark is started from its first sighting only; a second sighting of it in
          // the same scan would be correlated with the first through the new state.
          if (starting.insert(o.landmark_id).second) {
            new_landmarks.push_back(NewLandmark{i, o.landmark_id});
            last_association_[i] = SightingAssociation{Kind::kNewLandmark, o.landmark_id};
          }
          continue;
        }
      }
      sightings.push_back(s);
      ++sighting_count_[o.landmark_id];
      last_association_[i] = SightingAssociation{Kind::kMatched, o.landmark_id};
    }
  }
  std::vector<int> expiring;
  if (tentative) {
    mark_tentative(new_landmarks);
    split_tentative(&to_remove, &expiring);
  }
  if (!sightings.empty()) {
    // Gate lock-out protection, second stage: when a reopened scan (taken whole)
    // has not brought the filter back, the next reopen first inflates the pose covariance
    // just enough to admit the most plausible sighting rejected last, and gates the scan
    // again with it; the cross covariances are kept (G = I), so P stays positive
    // semi-definite.
    if (reopen_inflation_ > 1.0 && setup_.innovation_gate.reopen_after > 0 && reopens_in_row_ > 0 &&
        rejected_in_row_ >= setup_.innovation_gate.reopen_after) {
      state_.predict(state_.pose(), reopen_inflation_ * state_.pose_cov(),
                     Eigen::Matrix3d::Identity());
      reopen_inflation_ = 1.0;
      inflated_for_reopen_ = true;
    }
    if (Status st = correct(sightings); !st) return st;
  }
  // After the correction (its sightings name slots) and before new landmarks (a landmark
  // started now has not yet had a chance to be seen again).
  if (Status st = remove_landmarks(to_remove); !st) return st;
  if (Status st = drop_tentative(expiring); !st) return st;
  for (const NewLandmark& n : new_landmarks) {
    const Sighting& o = scan[n.index];
    if (Status st = add_landmark(n.id, Eigen::Vector2d(o.range_m, o.bearing_rad)); !st) return st;
    sighting_count_[n.id] = 1;
    signature_of_[n.id] = o.signature;
  }
  return Status::ok();
}

void GaussianFilter::advance_provisional(double dt_s) {
  if (setup_.problem != Problem::kSlam || !setup_.provisional.enabled()) return;
  clock_s_ += dt_s;
}

Status GaussianFilter::expire_tentative() {
  std::vector<int> closed;
  for (const auto& [id, t] : tentative_) {
    if (clock_s_ - t.first_seen_s > setup_.provisional.confirm_window_s) closed.push_back(id);
  }
  return drop_tentative(closed);
}

Status GaussianFilter::drop_tentative(const std::vector<int>& ids) {
  if (ids.empty()) return Status::ok();
  // Deleting a landmark's rows and columns is its exact marginalization: the pose and the
  // other landmarks keep what its sightings told them, as they would with the landmark kept.
  if (Status st = remove_from_state(ids); !st) return st;
  for (int id : ids) tentative_.erase(id);
  tentative_expired_ += static_cast<int>(ids.size());
  return Status::ok();
}

void GaussianFilter::mark_tentative(const std::vector<NewLandmark>& new_landmarks) {
  using Kind = SightingAssociation::Kind;
  const int needed = setup_.provisional.confirm_sightings;
  for (SightingAssociation& a : last_association_) {
    if (a.kind != Kind::kMatched) continue;
    const auto it = tentative_.find(a.landmark_id);
    if (it == tentative_.end()) continue;
    if (++it->second.sightings >= needed) {
      a.kind = Kind::kNewLandmark;  // confirmed: it enters the map now
      tentative_.erase(it);
      ++tentative_confirmed_;
    } else {
      a.kind = Kind::kProvisional;
    }
  }
  for (const NewLandmark& n : new_landmarks) {
    tentative_[n.id] = Tentative{clock_s_, 1};
    ++tentative_started_;
    last_association_[n.index] = SightingAssociation{Kind::kProvisional, n.id};
  }
}

void GaussianFilter::split_tentative(std::vector<int>* to_remove,
                                     std::vector<int>* expiring) const {
  auto is_tentative = [&](int id) { return tentative_.count(id) > 0; };
  for (int id : *to_remove) {
    if (is_tentative(id)) expiring->push_back(id);
  }
  to_remove->erase(std::remove_if(to_remove->begin(), to_remove->end(), is_tentative),
                   to_remove->end());
}

void GaussianFilter::associate_scan(const Scan& scan, std::vector<PairedSighting>* sightings,
                                    std::vector<NewLandmark>* new_landmarks,
                                    std::vector<int>* to_remove) {
  const Pose2 pose = state_.pose();
  const double reach_m = setup_.association.candidate_range_m;
  AssociationInput in;
  in.sensor_cov = setup_.noise.sensor_cov;
  std::vector<int> idx{0, 1, 2};            // P over the robot and the candidates in the state
  std::vector<PairedSighting> as_sighting;  // per candidate: what a pairing with it corrects
  auto offer = [&](int id, int signature, const Eigen::Vector2d& position_m, int slot) {
    const double range_m = (position_m - pose.head<2>()).norm();
    // Beyond the reach, or at the robot's centre (no bearing): not a candidate.
    if ((reach_m > 0.0 && range_m > reach_m) || !(range_m > 1e-9)) return;
    AssociationInput::Candidate c;
    c.id = id;
    c.signature = signature;
    c.z_hat = observe_landmark(pose, position_m, &c.H_pose, &c.H_landmark);
    PairedSighting s;
    s.z = Eigen::Vector2d::Zero();  // the paired sighting's, filled in below
    s.slot = slot;
    if (slot >= 0) {
      c.offset = static_cast<int>(idx.size());
      idx.push_back(GaussianState::index_of_slot(slot));
      idx.push_back(GaussianState::index_of_slot(slot) + 1);
    } else {
      c.H_landmark.setZero();
      s.known_position_m = position_m;
      s.landmark_id = id;
    }
    in.candidates.push_back(c);
    as_sighting.push_back(s);
  };
  if (setup_.problem == Problem::kLocalization) {
    for (const Landmark& l : setup_.known_map) offer(l.id, l.signature, {l.x_m, l.y_m}, -1);
  } else {
    for (int slot = 0; slot < state_.landmark_count(); ++slot) {
      const int id = state_.id_at(slot);
      const auto sig = signature_of_.find(id);
      offer(id, sig == signature_of_.end() ? 0 : sig->second, state_.landmark_mean(slot), slot);
    }
  }
  in.P = state_.block(idx);
  for (const Sighting& o : scan) {
    in.z.emplace_back(o.range_m, o.bearing_rad);
    in.z_signature.push_back(o.signature);
  }
  const AssociationResult result = associate(setup_.association, in);
  using Kind = SightingAssociation::Kind;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const int c = result.candidate_of_z[i];
    if (c >= 0) {
      PairedSighting s = as_sighting[static_cast<std::size_t>(c)];
      s.z = in.z[i];
      sightings->push_back(s);
      const int id = in.candidates[static_cast<std::size_t>(c)].id;
      ++sighting_count_[id];
      last_association_[i] = SightingAssociation{Kind::kMatched, id};
    } else if (setup_.problem == Problem::kSlam && result.starts_landmark[i]) {
      const int id = next_own_id_++;
      new_landmarks->push_back(NewLandmark{i, id});
      last_association_[i] = SightingAssociation{Kind::kNewLandmark, id};
    }
  }
  const int prune_misses = setup_.association.prune_misses;
  if (setup_.problem != Problem::kSlam || prune_misses <= 0) return;
  std::vector<char> paired(in.candidates.size(), 0);
  for (int c : result.candidate_of_z) {
    if (c >= 0) paired[static_cast<std::size_t>(c)] = 1;
  }
  for (std::size_t c = 0; c < in.candidates.size(); ++c) {
    const AssociationInput::Candidate& cand = in.candidates[c];
    if (paired[c] || as_sighting[c].slot < 0) continue;
    // Variance of the predicted range: its row of H over the pose and this landmark (and
    // of the bearing, the next row, when the sensor's view is not all around).
    Eigen::Matrix<double, 1, 5> h;
    h << cand.H_pose.row(0), cand.H_landmark.row(0);
    const std::vector<int> at{0, 1, 2, cand.offset, cand.offset + 1};
    const double var = (h * in.P(at, at) * h.transpose())(0, 0) + in.sensor_cov(0, 0);
    double bearing_var = 0.0;
    if (setup_.association.sensor_half_fov_rad > 0.0) {
      h << cand.H_pose.row(1), cand.H_landmark.row(1);
      bearing_var = (h * in.P(at, at) * h.transpose())(0, 0) + in.sensor_cov(1, 1);
    }
    if (!predicted_in_view(setup_.association, cand.z_hat(0), var, cand.z_hat(1), bearing_var)) {
      continue;
    }
    const int unseen = ++unseen_in_view_[cand.id];
    if (unseen - sighting_count_[cand.id] >= prune_misses) to_remove->push_back(cand.id);
  }
}

Status GaussianFilter::remove_landmarks(const std::vector<int>& ids) {
  if (ids.empty()) return Status::ok();
  if (Status st = remove_from_state(ids); !st) return st;
  removed_ids_.insert(removed_ids_.end(), ids.begin(), ids.end());
  return Status::ok();
}

Status GaussianFilter::remove_from_state(const std::vector<int>& ids) {
  // The gate's per-landmark counters are by slot, and slots shift down.
  std::unordered_map<int, int> rejected_by_id;
  for (const auto& [slot, count] : rejected_in_row_by_slot_)
    rejected_by_id[state_.id_at(slot)] = count;
  if (Status st = state_.remove_landmarks(ids); !st) return st;
  rejected_in_row_by_slot_.clear();
  for (const auto& [id, count] : rejected_by_id) {
    if (const int slot = state_.slot_of(id); slot >= 0) rejected_in_row_by_slot_[slot] = count;
  }
  for (int id : ids) {
    sighting_count_.erase(id);
    unseen_in_view_.erase(id);
    signature_of_.erase(id);
  }
  return Status::ok();
}

std::vector<LandmarkEstimate> GaussianFilter::landmarks() const {
  std::vector<LandmarkEstimate> out;
  out.reserve(static_cast<std::size_t>(state_.landmark_count()));
  for (int slot = 0; slot < state_.landmark_count(); ++slot) {
    if (tentative_.count(state_.id_at(slot))) continue;
    out.push_back(estimate_at(slot));
  }
  return out;
}

std::vector<LandmarkEstimate> GaussianFilter::provisional_landmarks() const {
  std::vector<LandmarkEstimate> out;
  if (tentative_.empty()) return out;
  out.reserve(tentative_.size());
  for (int slot = 0; slot < state_.landmark_count(); ++slot) {
    if (tentative_.count(state_.id_at(slot))) out.push_back(estimate_at(slot));
  }
  return out;
}

LandmarkEstimate GaussianFilter::estimate_at(int slot) const {
  LandmarkEstimate e;
  e.id = state_.id_at(slot);
  e.mean_m = state_.landmark_mean(slot);
  e.cov_m2 = state_.landmark_cov(slot);
  auto it = sighting_count_.find(e.id);
  e.observations = it == sighting_count_.end() ? 0 : it->second;
  return e;
}

std::vector<int> GaussianFilter::involved_indices(const std::vector<PairedSighting>& sightings,
                                                  std::vector<int>* local_index) {
  std::vector<int> idx{0, 1, 2};
  std::unordered_map<int, int> local_by_slot;
  local_index->assign(sightings.size(), -1);
  for (std::size_t i = 0; i < sightings.size(); ++i) {
    const int slot = sightings[i].slot;
    if (slot < 0) continue;
    auto [it, inserted] = local_by_slot.try_emplace(slot, static_cast<int>(idx.size()));
    if (inserted) {
      idx.push_back(GaussianState::index_of_slot(slot));
      idx.push_back(GaussianState::index_of_slot(slot) + 1);
    }
    (*local_index)[i] = it->second;
  }
  return idx;
}

Eigen::MatrixXd GaussianFilter::stacked_sensor_cov(std::size_t sightings) const {
  const auto m = static_cast<Eigen::Index>(2 * sightings);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index i = 0; i < m; i += 2) Q.block<2, 2>(i, i) = setup_.noise.sensor_cov;
  return Q;
}

Status GaussianFilter::gated_update(const std::vector<int>& idx, const Eigen::MatrixXd& H,
                                    const Eigen::MatrixXd& S, const Eigen::VectorXd& nu,
                                    const std::vector<PairedSighting>& sightings_in) {
  // The consider block's cross covariance follows the rows the state update takes.
  auto update = [&](const Eigen::MatrixXd& H_k, const Eigen::MatrixXd& S_k,
                    const Eigen::VectorXd& nu_k, const std::vector<Eigen::Index>& kept) {
    last_innovation_ = Innovation{nu_k, S_k};
    Status st = state_.update(idx, H_k, S_k, nu_k);
    if (st && consider_) consider_->commit(kept);
    return st;
  };
  auto all_rows = [&] {
    std::vector<Eigen::Index> all(static_cast<std::size_t>(nu.size() / 2));
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<Eigen::Index>(i);
    return all;
  };
  if (!(setup_.innovation_gate.probability > 0.0)) return update(H, S, nu, all_rows());
  // Chi-square gate per sighting (Bar-Shalom, Li, Kirubarajan 2001, section 5.3.4 on
  // validation regions); for 2 degrees of freedom the quantile is closed form,
  // -2 ln(1 - p).
  const double threshold =
      -2.0 * std::log1p(-std::min(setup_.innovation_gate.probability, 1.0 - 1e-16));
  // Lock-out protection: the robot's (every sighting rejected since the last accepted one)
  // and, in SLAM, each landmark's (a landmark started from a bad first sighting would
  // otherwise reject all its later, good, sightings while the others keep the robot's
  // counter at zero).
  const int reopen_after = setup_.innovation_gate.reopen_after;
  // Without an inflation to apply (none found), the reopened scan is taken whole.
  const bool reopen = reopen_after > 0 && rejected_in_row_ >= reopen_after && !inflated_for_reopen_;
  inflated_for_reopen_ = false;
  if (reopen) ++reopens_in_row_;
  const Eigen::Index sightings = nu.size() / 2;
  std::vector<Eigen::Index> keep;
  double best_inflation = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < sightings; ++i) {
    const Eigen::Matrix2d S_i = S.block<2, 2>(2 * i, 2 * i);
    const Eigen::Vector2d nu_i = nu.segment<2>(2 * i);
    Eigen::LLT<Eigen::Matrix2d> llt(S_i);
    // A block that does not factor is left to state_.update to report.
    const double d2 = llt.info() == Eigen::Success ? nu_i.dot(llt.solve(nu_i)) : 0.0;
    const int slot = sightings_in[static_cast<std::size_t>(i)].slot;
    int* slot_rejected = slot >= 0 ? &rejected_in_row_by_slot_[slot] : nullptr;
    const bool slot_reopen = slot_rejected && reopen_after > 0 && *slot_rejected >= reopen_after;
    if (d2 <= threshold) reopens_in_row_ = 0;
    if (reopen || slot_reopen || d2 <= threshold) {
      keep.push_back(i);
      if (slot_rejected) *slot_rejected = 0;
      continue;
    }
    if (slot_rejected) ++*slot_rejected;
    // The factor lambda on the state part A = S_i - Q of S_i that puts this sighting on the
    // gate, nu^T (lambda A + Q)^-1 nu = threshold, by bisection on log(lambda).
    const Eigen::Matrix2d A = S_i - setup_.noise.sensor_cov;
    auto inside = [&](double lambda) {
      const Eigen::Matrix2d S_l = lambda * A + setup_.noise.sensor_cov;
      return nu_i.dot(S_l.ldlt().solve(nu_i)) <= threshold;
    };
    double lo = 1.0, hi = 1e12;
    if (inside(hi)) {
      for (int it = 0; it < 60; ++it) {
        const double mid = std::sqrt(lo * hi);
        (inside(mid) ? hi : lo) = mid;
      }
      best_inflation = std::min(best_inflation, hi);
    }
  }
  const auto rejected = static_cast<int>(sightings - static_cast<Eigen::Index>(keep.size()));
  gated_out_count_ += rejected;
  rejected_in_row_ = keep.empty() ? rejected_in_row_ + rejected : 0;
  if (keep.empty() && std::isfinite(best_inflation)) reopen_inflation_ = best_inflation;
  if (keep.empty()) return Status::ok();
  if (static_cast<Eigen::Index>(keep.size()) == sightings) return update(H, S, nu, keep);

  const auto m = static_cast<Eigen::Index>(2 * keep.size());
  Eigen::MatrixXd H_kept(m, H.cols()), S_kept(m, m);
  Eigen::VectorXd nu_kept(m);
  for (std::size_t a = 0; a < keep.size(); ++a) {
    const auto ra = static_cast<Eigen::Index>(2 * a);
    H_kept.middleRows<2>(ra) = H.middleRows<2>(2 * keep[a]);
    nu_kept.segment<2>(ra) = nu.segment<2>(2 * keep[a]);
    for (std::size_t b = 0; b < keep.size(); ++b) {
      S_kept.block<2, 2>(ra, static_cast<Eigen::Index>(2 * b)) =
          S.block<2, 2>(2 * keep[a], 2 * keep[b]);
    }
  }
  return update(H_kept, S_kept, nu_kept, keep);
}

}  // namespace slamlab
