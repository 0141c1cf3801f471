#include "core/provisional_landmarks.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <limits>

#include "core/association.hpp"
#include "core/range_bearing.hpp"

namespace slamlab {

ProvisionalRules::ProvisionalRules(const ProvisionalParams& provisional,
                                   const AssociationParams& association,
                                   const Eigen::Matrix2d& sensor_cov_in)
    : params(provisional),
      by_identity(association.method == AssociationMethod::kKnown),
      pairing_gate_d2(chi_square_quantile_even_dof(2, association.pairing_gate_probability)),
      use_signature(association.use_signature),
      sensor_cov(sensor_cov_in) {}

std::vector<int> ProvisionalList::expire(const ProvisionalRules& rules, double now_s) {
  std::vector<int> ids;
  const double window_s = rules.params.confirm_window_s;
  const auto closed = [&](const ProvisionalLandmark& l) {
    if (!(now_s - l.first_seen_s > window_s)) return false;
    ids.push_back(l.id);
    return true;
  };
  landmarks_.erase(std::remove_if(landmarks_.begin(), landmarks_.end(), closed), landmarks_.end());
  expired_ += static_cast<int>(ids.size());
  return ids;
}

namespace {

// The position an offer implies in its frame, with the sensor noise's covariance.
void offer_point(const ProvisionalOffer& o, const Eigen::Matrix2d& Q, Eigen::Vector2d* point_m,
                 Eigen::Matrix2d* cov_m2) {
  Eigen::Matrix2d J_z;
  *point_m = landmark_from_sighting(o.frame_pose, o.z, nullptr, &J_z);
  const Eigen::Matrix2d c = J_z * Q * J_z.transpose();
  *cov_m2 = 0.5 * (c + c.transpose());
}

}  // namespace

std::vector<ProvisionalOutcome> ProvisionalList::observe(
    const ProvisionalRules& rules, double now_s, const std::vector<ProvisionalOffer>& offers,
    const std::function<int(std::size_t)>& new_id, std::vector<ProvisionalLandmark>* confirmed) {
  using Kind = ProvisionalOutcome::Kind;
  const std::size_t n = offers.size();
  std::vector<ProvisionalOutcome> out(n);
  std::vector<Eigen::Vector2d> point(n);
  std::vector<Eigen::Matrix2d> cov(n);
  for (std::size_t i = 0; i < n; ++i) offer_point(offers[i], rules.sensor_cov, &point[i], &cov[i]);

  // Pairings: by id, or every compatible one within the gate, nearest first.
  std::vector<int> landmark_of(n, -1);
  std::vector<char> taken(landmarks_.size(), 0);
  if (rules.by_identity) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < landmarks_.size(); ++j) {
        if (landmarks_[j].id != offers[i].sensor_id) continue;
        if (!taken[j]) {
          landmark_of[i] = static_cast<int>(j);
          taken[j] = 1;
        } else {
          out[i].kind = Kind::kIgnored;  // a second sighting of it in one scan
          landmark_of[i] = -2;
        }
      }
    }
  } else {
    struct Pairing {
      double d2;
      std::size_t offer, landmark;
    };
    std::vector<Pairing> all;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < landmarks_.size(); ++j) {
        const ProvisionalLandmark& l = landmarks_[j];
        if (rules.use_signature && offers[i].signature != 0 && l.signature != 0 &&
            offers[i].signature != l.signature) {
          continue;
        }
        const Eigen::Vector2d d = point[i] - l.mean_m;
        const Eigen::LLT<Eigen::Matrix2d> llt(cov[i] + l.cov_m2);
        if (llt.info() != Eigen::Success) continue;
        const double d2 = d.dot(llt.solve(d));
        if (std::isfinite(d2) && d2 <= rules.pairing_gate_d2) all.push_back({d2, i, j});
      }
    }
    std::sort(all.begin(), all.end(), [](const Pairing& a, const Pairing& b) {
      if (a.d2 != b.d2) return a.d2 < b.d2;
      return a.offer != b.offer ? a.offer < b.offer : a.landmark < b.landmark;
    });
    for (const Pairing& p : all) {
      if (landmark_of[p.offer] >= 0 || taken[p.landmark]) continue;
      landmark_of[p.offer] = static_cast<int>(p.landmark);
      taken[p.landmark] = 1;
    }
  }

  std::vector<char> entering(landmarks_.size(), 0);
  std::vector<int> entry_order;  // landmark indices, in the order of the offers
  std::vector<int> seen_ids;     // known identities: ids started by this scan
  const std::size_t before = landmarks_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const ProvisionalSighting sighting{offers[i].z, offers[i].frame_pose, offers[i].frame_cov};
    if (landmark_of[i] == -2) continue;
    if (landmark_of[i] < 0) {
      if (rules.by_identity) {
        // A landmark is started from its first sighting in a scan only.
        if (std::find(seen_ids.begin(), seen_ids.end(), offers[i].sensor_id) != seen_ids.end()) {
          continue;
        }
        seen_ids.push_back(offers[i].sensor_id);
      }
      ProvisionalLandmark l;
      l.id = rules.by_identity ? offers[i].sensor_id : new_id(i);
      l.signature = offers[i].signature;
      l.first_seen_s = now_s;
      l.mean_m = point[i];
      l.cov_m2 = cov[i];
      l.world_m = landmark_from_sighting(offers[i].world_pose, offers[i].z);
      l.sightings.push_back(sighting);
      out[i] = {Kind::kStarted, l.id};
      landmarks_.push_back(std::move(l));
      ++started_;
      continue;
    }
    ProvisionalLandmark& l = landmarks_[static_cast<std::size_t>(landmark_of[i])];
    // Independent fusion of the two positions (a Kalman update with the point as a direct
    // measurement of the landmark).
    const Eigen::Matrix2d S = l.cov_m2 + cov[i];
    const Eigen::Matrix2d K = S.llt().solve(l.cov_m2).transpose();
    l.mean_m += K * (point[i] - l.mean_m);
    const Eigen::Matrix2d c = l.cov_m2 - K * l.cov_m2;
    l.cov_m2 = 0.5 * (c + c.transpose());
    l.world_m = landmark_from_sighting(offers[i].world_pose, offers[i].z);
    l.sightings.push_back(sighting);
    out[i] = {Kind::kPaired, l.id};
    if (static_cast<int>(l.sightings.size()) >= rules.params.confirm_sightings) {
      out[i].kind = Kind::kConfirmed;
      entering[static_cast<std::size_t>(landmark_of[i])] = 1;
      entry_order.push_back(landmark_of[i]);
    }
  }
  if (entry_order.empty()) return out;
  for (int j : entry_order)
    confirmed->push_back(std::move(landmarks_[static_cast<std::size_t>(j)]));
  std::vector<ProvisionalLandmark> kept;
  kept.reserve(landmarks_.size() - entry_order.size());
  for (std::size_t j = 0; j < landmarks_.size(); ++j) {
    if (j >= before || !entering[j]) kept.push_back(std::move(landmarks_[j]));
  }
  landmarks_ = std::move(kept);
  confirmed_ += static_cast<int>(entry_order.size());
  return out;
}

std::vector<LandmarkEstimate> ProvisionalList::estimates() const {
  std::vector<LandmarkEstimate> out;
  out.reserve(landmarks_.size());
  for (const ProvisionalLandmark& l : landmarks_) {
    out.push_back(
        LandmarkEstimate{l.id, l.world_m, l.cov_m2, static_cast<int>(l.sightings.size())});
  }
  return out;
}

Eigen::Vector2d provisional_sighting_from(const ProvisionalSighting& s, const Pose2& now) {
  if (s.frame_pose == now) return s.z;
  return observe_landmark(now, landmark_from_sighting(s.frame_pose, s.z));
}

}  // namespace slamlab
