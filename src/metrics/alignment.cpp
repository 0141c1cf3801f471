#include "metrics/alignment.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace slamlab {

Eigen::Vector2d RigidTransform2::apply(const Eigen::Vector2d& p) const {
  const double c = std::cos(rotation_rad), s = std::sin(rotation_rad);
  return Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y()) + translation_m;
}

std::optional<RigidTransform2> align_rigid_2d(const std::vector<Eigen::Vector2d>& from,
                                              const std::vector<Eigen::Vector2d>& to) {
  if (from.size() != to.size() || from.size() < 2) return std::nullopt;
  Eigen::Vector2d mean_from = Eigen::Vector2d::Zero(), mean_to = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    mean_from += from[i];
    mean_to += to[i];
  }
  mean_from /= static_cast<double>(from.size());
  mean_to /= static_cast<double>(to.size());
  // Umeyama (1991), eqs. 38-40 without scale: R maximizes trace(R^T Sigma_xy), in 2-D the
  // angle of the summed cross and dot products of the centred pairs (see the header).
  double cross = 0.0, dot = 0.0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector2d a = from[i] - mean_from, b = to[i] - mean_to;
    cross += a.x() * b.y() - a.y() * b.x();
    dot += a.dot(b);
  }
  RigidTransform2 t;
  t.rotation_rad = std::atan2(cross, dot);
  t.translation_m =
      mean_to - RigidTransform2{t.rotation_rad, Eigen::Vector2d::Zero()}.apply(mean_from);
  return t;
}

ReplayScores score_replay(const RunRecord& record, const FilterTrack& track) {
  ReplayScores s;
  s.metrics = compute_metrics(record, track);
  if (!record.reference_fixes.empty()) s.reference = score_against_fixes(record, track);
  if (record.problem != Problem::kSlam || track.snapshots.empty() || !record.has_truth) return s;
  std::unordered_map<int, Eigen::Vector2d> truth;
  for (const Landmark& l : record.true_landmarks) truth[l.id] = Eigen::Vector2d(l.x_m, l.y_m);
  std::vector<Eigen::Vector2d> est, ref;
  for (const LandmarkEstimate& e : track.snapshots.back().landmarks) {
    if (auto it = truth.find(e.id); it != truth.end()) {
      est.push_back(e.mean_m);
      ref.push_back(it->second);
    }
  }
  s.alignment = align_rigid_2d(est, ref);
  if (!s.alignment) return s;
  double sq = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i)
    sq += (s.alignment->apply(est[i]) - ref[i]).squaredNorm();
  s.landmark_rmse_aligned_m = std::sqrt(sq / static_cast<double>(est.size()));
  double pos_sq = 0.0;
  for (std::size_t k = 0; k < track.mean.size(); ++k) {
    pos_sq +=
        (s.alignment->apply(track.mean[k].head<2>()) - record.true_pose[k].head<2>()).squaredNorm();
  }
  if (!track.mean.empty())
    s.position_rmse_aligned_m = std::sqrt(pos_sq / static_cast<double>(track.mean.size()));
  return s;
}

ReferenceScores score_against_fixes(const RunRecord& record, const FilterTrack& track) {
  ReferenceScores r;
  if (!track.snapshots.empty()) {
    for (const LandmarkEstimate& l : track.snapshots.back().landmarks) {
      ++r.landmarks_mapped;
      if (l.observations < kSpuriousBelowSightings) ++r.landmarks_spurious;
    }
  }
  const std::size_t ran = std::min(track.mean.size(), record.t_s.size());
  if (ran < 2) return r;
  std::vector<Eigen::Vector2d> est, ref;
  std::size_t k = 1;
  for (const PositionFix& f : record.reference_fixes) {
    if (f.t_s < record.t_s[0] || f.t_s > record.t_s[ran - 1]) continue;
    while (k + 1 < ran && record.t_s[k] < f.t_s) ++k;
    const double t0 = record.t_s[k - 1];
    const double t1 = record.t_s[k];
    const double w = t1 > t0 ? std::clamp((f.t_s - t0) / (t1 - t0), 0.0, 1.0) : 1.0;
    est.push_back((1.0 - w) * track.mean[k - 1].head<2>() + w * track.mean[k].head<2>());
    ref.push_back(f.position_m);
  }
  r.fixes_scored = static_cast<int>(est.size());
  r.alignment = align_rigid_2d(est, ref);
  if (!r.alignment) return r;
  double sq = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const double e2 = (r.alignment->apply(est[i]) - ref[i]).squaredNorm();
    sq += e2;
    worst = std::max(worst, e2);
  }
  r.reference_rmse_m = std::sqrt(sq / static_cast<double>(est.size()));
  r.reference_max_error_m = std::sqrt(worst);
  return r;
}

}  // namespace slamlab
