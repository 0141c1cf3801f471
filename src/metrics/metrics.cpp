#include "metrics/metrics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "core/angles.hpp"
#include "metrics/chi_square.hpp"

namespace slamlab {

double correlation_condition_number(const Eigen::Matrix3d& cov) {
  const Eigen::Vector3d variance = cov.diagonal();
  if (!(variance.minCoeff() > 0.0) || !cov.allFinite()) {
    return std::numeric_limits<double>::infinity();
  }
  const Eigen::Vector3d inv_std = variance.cwiseSqrt().cwiseInverse();
  const Eigen::Matrix3d correlation = inv_std.asDiagonal() * cov * inv_std.asDiagonal();
  const Eigen::Vector3d eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(correlation, Eigen::EigenvaluesOnly)
          .eigenvalues();  // ascending
  if (!(eigenvalues(0) > 0.0)) return std::numeric_limits<double>::infinity();
  return eigenvalues(2) / eigenvalues(0);
}

std::optional<double> pose_nees(const Pose2& truth, const Pose2& mean, const Eigen::Matrix3d& cov) {
  if (!(correlation_condition_number(cov) <= kMaxNeesConditionNumber)) return std::nullopt;
  Eigen::LLT<Eigen::Matrix3d> llt(cov);
  if (llt.info() != Eigen::Success) return std::nullopt;
  Eigen::Vector3d e = truth - mean;
  e(2) = angle_diff(truth(2), mean(2));
  const Eigen::Vector3d whitened = llt.matrixL().solve(e);
  return whitened.squaredNorm();
}

void NisSummary::add(double nis, int dof) {
  if (dof <= 0 || std::isnan(nis)) return;
  // Inside [q(0.025), q(0.975)] of chi2(dof), by the CDF: one evaluation, no quantile.
  const double p = chi_square_cdf(nis, dof);
  if (p >= 0.025 && p <= 0.975) ++inside;
  ++steps;
  sum += nis;
  dof_sum += dof;
}

void NisSummary::add(const NisSummary& other) {
  steps += other.steps;
  sum += other.sum;
  dof_sum += other.dof_sum;
  inside += other.inside;
}

std::optional<double> NisSummary::anis() const {
  if (steps == 0) return std::nullopt;
  return sum / static_cast<double>(steps);
}

std::optional<double> NisSummary::anis_expected() const {
  if (steps == 0) return std::nullopt;
  return static_cast<double>(dof_sum) / static_cast<double>(steps);
}

std::optional<ChiSquareBand> NisSummary::anis_band() const {
  if (steps == 0) return std::nullopt;
  return chi_square_sum_band(dof_sum, steps);
}

std::optional<double> NisSummary::in_95_band() const {
  if (steps == 0) return std::nullopt;
  return static_cast<double>(inside) / static_cast<double>(steps);
}

NisSummary summarize_nis(const std::vector<double>& nis, const std::vector<int>& dof) {
  NisSummary s;
  for (std::size_t k = 0; k < nis.size() && k < dof.size(); ++k) s.add(nis[k], dof[k]);
  return s;
}

namespace {

// Whether the record has the truth of every sighting the track saw, and the track what it
// made of each.
bool association_known(const RunRecord& record, const FilterTrack& track) {
  const std::size_t steps = track.mean.size();
  if (track.association.size() < steps || record.scan_truth.size() < steps) return false;
  for (std::size_t k = 0; k < steps; ++k) {
    const std::size_t n = record.scan[k].size();
    if (record.scan_truth[k].size() != n || track.association[k].size() != n) return false;
  }
  return true;
}

// The truth of the sighting that started each estimated landmark, by estimator id: the
// sighting its id counts to (FilterTrack::landmark_ids_are_sighting_ordinals), or else the
// first the track reported as starting it.
class Founders {
 public:
  Founders(const RunRecord& record, const FilterTrack& track) : record_(record) {
    by_ordinal_ = track.landmark_ids_are_sighting_ordinals;
    if (by_ordinal_) {
      first_ordinal_.reserve(record.scan.size() + 1);
      std::int64_t total = 0;
      for (const Scan& scan : record.scan) {
        first_ordinal_.push_back(total);
        total += static_cast<std::int64_t>(scan.size());
      }
      first_ordinal_.push_back(total);
      return;
    }
    for (std::size_t k = 0; k < track.mean.size(); ++k) {
      for (std::size_t i = 0; i < track.association[k].size(); ++i) {
        const SightingAssociation& a = track.association[k][i];
        // A tentative landmark was founded by its first sighting, not by the one confirming it.
        if (a.kind == SightingAssociation::Kind::kNewLandmark ||
            a.kind == SightingAssociation::Kind::kProvisional) {
          by_id_.try_emplace(a.landmark_id, &record.scan_truth[k][i]);
        }
      }
    }
  }

  // Null when unknown.
  const SightingTruth* of(int id) const {
    if (!by_ordinal_) {
      const auto f = by_id_.find(id);
      return f == by_id_.end() ? nullptr : f->second;
    }
    const std::int64_t ordinal = static_cast<std::int64_t>(id) - 1;
    if (ordinal < 0 || ordinal >= first_ordinal_.back()) return nullptr;
    const auto k = static_cast<std::size_t>(
        std::upper_bound(first_ordinal_.begin(), first_ordinal_.end(), ordinal) -
        first_ordinal_.begin() - 1);
    const auto i = static_cast<std::size_t>(ordinal - first_ordinal_[k]);
    if (k >= record_.scan_truth.size() || i >= record_.scan_truth[k].size()) return nullptr;
    return &record_.scan_truth[k][i];
  }

 private:
  const RunRecord& record_;
  bool by_ordinal_ = false;
  std::vector<std::int64_t> first_ordinal_;  // per step, then the total
  std::unordered_map<int, const SightingTruth*> by_id_;
};

// association_outcomes with the founders already found (association_known holds).
AssociationOutcomes outcomes_with(const RunRecord& record, const FilterTrack& track,
                                  const Founders& founders) {
  const bool slam = record.problem == Problem::kSlam;
  AssociationOutcomes out;
  std::unordered_set<int> started;               // ids seen starting, in step order
  std::unordered_map<int, int> estimates_of;     // true landmark id -> estimates started
  std::unordered_map<int, int> tentative_since;  // tentative landmark id -> founding step
  AssociationOutcomes::Provisional held;
  double delay_sum = 0.0;
  using Kind = SightingAssociation::Kind;
  for (std::size_t k = 0; k < track.mean.size(); ++k) {
    for (std::size_t i = 0; i < track.association[k].size(); ++i) {
      const SightingAssociation& a = track.association[k][i];
      const SightingTruth& t = record.scan_truth[k][i];
      ++out.sightings;
      if (a.kind == Kind::kRejected) {
        ++(t.clutter ? out.clutter_rejected : out.missed);
      } else if (a.kind == Kind::kProvisional) {
        ++(t.clutter ? out.clutter_tentative : out.tentative);
        if (started.insert(a.landmark_id).second) {
          tentative_since[a.landmark_id] = static_cast<int>(k);
          ++held.started;
          if (t.clutter) ++held.started_clutter;
        }
      } else if (a.kind == Kind::kNewLandmark) {
        started.insert(a.landmark_id);
        if (const auto since = tentative_since.find(a.landmark_id);
            since != tentative_since.end()) {
          ++held.confirmed;
          const SightingTruth* f = founders.of(a.landmark_id);
          if (f == nullptr || f->clutter) {
            ++held.confirmed_clutter;
          } else {
            const int delay = static_cast<int>(k) - since->second;
            delay_sum += delay;
            held.entry_delay_steps_max = std::max(held.entry_delay_steps_max, delay);
          }
          tentative_since.erase(since);
        }
        if (t.clutter) {
          ++out.clutter_landmarks;
        } else {
          ++(estimates_of[t.landmark_id]++ == 0 ? out.new_landmarks : out.duplicate_landmarks);
        }
      } else if (t.clutter) {
        ++out.clutter_matched;
      } else {
        // Localization: the id is the known map's. SLAM: the landmark it was started from.
        bool same = a.landmark_id == t.landmark_id;
        if (slam) {
          const SightingTruth* f = founders.of(a.landmark_id);
          same = f != nullptr && !f->clutter && f->landmark_id == t.landmark_id;
        }
        ++(same ? out.correct : out.wrong);
      }
    }
  }
  out.slam = slam;
  if (!slam) return out;
  if (held.started > 0) {
    const int real_confirmed = held.confirmed - held.confirmed_clutter;
    if (real_confirmed > 0) held.entry_delay_steps_mean = delay_sum / real_confirmed;
    // Whatever is neither confirmed nor in the final list expired.
    int pending_clutter = 0;
    if (!track.snapshots.empty()) {
      for (const LandmarkEstimate& e : track.snapshots.back().provisional) {
        if (tentative_since.count(e.id) == 0) continue;
        ++held.pending;
        const SightingTruth* f = founders.of(e.id);
        if (f != nullptr && f->clutter) ++pending_clutter;
      }
    }
    held.expired = std::max(0, held.started - held.confirmed - held.pending);
    held.expired_clutter =
        std::max(0, held.started_clutter - held.confirmed_clutter - pending_clutter);
    out.provisional = held;
  }
  for (int id : track.removed_landmarks) {
    ++out.landmarks_pruned;
    const SightingTruth* f = founders.of(id);
    if (f != nullptr && f->clutter) ++out.pruned_clutter;
  }
  // As compute_metrics scores the map: the first estimate of a true landmark stands for it.
  if (!track.snapshots.empty()) {
    std::unordered_map<int, int> estimates_in_map;
    for (const LandmarkEstimate& e : track.snapshots.back().landmarks) {
      const SightingTruth* f = founders.of(e.id);
      if (f == nullptr || f->clutter || estimates_in_map[f->landmark_id]++ > 0) {
        ++out.spurious_landmarks;
      }
    }
  }
  return out;
}

}  // namespace

std::optional<AssociationOutcomes> association_outcomes(const RunRecord& record,
                                                        const FilterTrack& track) {
  if (!association_known(record, track)) return std::nullopt;
  return outcomes_with(record, track, Founders(record, track));
}

FilterMetrics compute_metrics(const RunRecord& record, const FilterTrack& track) {
  FilterMetrics m;
  m.name = track.name;
  m.status = track.status;
  m.reason = track.reason;
  m.diverged_step = track.diverged_step;
  m.runtime_us_per_step = track.runtime_us_per_step;

  const std::size_t steps = track.mean.size();
  const ChiSquareBand band = chi_square_band(3);
  double position_sq = 0.0, heading_sq = 0.0, nees_sum = 0.0;
  int nees_count = 0, nees_inside = 0;
  m.nees.assign(steps, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t k = 0; k < steps; ++k) {
    const Pose2& truth = record.true_pose[k];
    const Pose2& est = track.mean[k];
    position_sq += (truth.head<2>() - est.head<2>()).squaredNorm();
    heading_sq += std::pow(angle_diff(truth(2), est(2)), 2);
    if (std::optional<double> nees = pose_nees(truth, est, track.pose_cov[k])) {
      m.nees[k] = *nees;
      nees_sum += *nees;
      ++nees_count;
      if (band.contains(*nees)) ++nees_inside;
    } else {
      ++m.nees_undefined_steps;
    }
  }
  if (steps > 0) {
    m.position_rmse_m = std::sqrt(position_sq / static_cast<double>(steps));
    m.heading_rmse_rad = std::sqrt(heading_sq / static_cast<double>(steps));
    m.final_position_error_m =
        (record.true_pose[steps - 1].head<2>() - track.mean[steps - 1].head<2>()).norm();
  }
  if (nees_count > 0) {
    m.anees = nees_sum / nees_count;
    m.nees_in_95_band = static_cast<double>(nees_inside) / nees_count;
    m.anees_band = chi_square_band(3, nees_count);
  }
  m.nis = summarize_nis(track.nis, track.nis_dof);

  m.association_method = track.association_method;
  // One search for the founders, for the outcomes and for the map below.
  std::optional<Founders> founders;
  if (association_known(record, track)) {
    founders.emplace(record, track);
    m.association = outcomes_with(record, track, *founders);
  }

  // Sightings per landmark as fed to the filter, up to the last step it ran: of the landmark
  // really seen when the truth is known, else of the id reported.
  const bool truth_known = record.scan_truth.size() >= steps;
  std::unordered_map<int, int> sightings, first_seen;
  for (std::size_t k = 0; k < steps && k < record.scan.size(); ++k) {
    for (std::size_t i = 0; i < record.scan[k].size(); ++i) {
      int id = record.scan[k][i].landmark_id;
      if (truth_known && i < record.scan_truth[k].size()) {
        const SightingTruth& t = record.scan_truth[k][i];
        if (t.clutter) continue;
        id = t.landmark_id;
      }
      ++sightings[id];
      first_seen.try_emplace(id, static_cast<int>(k));
    }
  }
  // The estimate standing for each true landmark (see the header).
  std::unordered_map<int, const LandmarkEstimate*> mapped;
  if (!track.snapshots.empty()) {
    for (const LandmarkEstimate& e : track.snapshots.back().landmarks) {
      int true_id = e.id;
      if (founders) {
        const SightingTruth* f = founders->of(e.id);
        if (f == nullptr || f->clutter) continue;
        true_id = f->landmark_id;
      }
      mapped.try_emplace(true_id, &e);
    }
  }
  double landmark_sq = 0.0;
  for (const Landmark& l : record.true_landmarks) {
    LandmarkError row;
    row.id = l.id;
    row.true_x_m = l.x_m;
    row.true_y_m = l.y_m;
    auto s = sightings.find(l.id);
    row.observations = s == sightings.end() ? 0 : s->second;
    auto f = first_seen.find(l.id);
    row.first_seen_step = f == first_seen.end() ? -1 : f->second;
    if (auto it = mapped.find(l.id); it != mapped.end()) {
      const LandmarkEstimate& e = *it->second;
      row.mapped = true;
      row.est_x_m = e.mean_m.x();
      row.est_y_m = e.mean_m.y();
      row.error_m = (e.mean_m - Eigen::Vector2d(l.x_m, l.y_m)).norm();
      row.std_x_m = std::sqrt(std::max(0.0, e.cov_m2(0, 0)));
      row.std_y_m = std::sqrt(std::max(0.0, e.cov_m2(1, 1)));
      landmark_sq += row.error_m * row.error_m;
      ++m.landmarks_mapped;
    }
    m.landmarks.push_back(row);
  }
  if (m.landmarks_mapped > 0) m.landmark_rmse_m = std::sqrt(landmark_sq / m.landmarks_mapped);
  return m;
}

}  // namespace slamlab
