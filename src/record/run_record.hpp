#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/estimator.hpp"
#include "core/types.hpp"

namespace slamlab {

// How a filter's run ended: it ran every step, or a step failed (its Status).
enum class TrackStatus { kOk, kDiverged };

// "ok" or "diverged", as run.json, metrics.json and the report spell them.
inline const char* track_status_name(TrackStatus status) {
  return status == TrackStatus::kOk ? "ok" : "diverged";
}

// The status track_status_name spells `name`; nullopt for any other text.
inline std::optional<TrackStatus> track_status_from_name(const std::string& name) {
  if (name == track_status_name(TrackStatus::kOk)) return TrackStatus::kOk;
  if (name == track_status_name(TrackStatus::kDiverged)) return TrackStatus::kDiverged;
  return std::nullopt;
}

// The landmark estimates of one filter at one step (kept at frame steps and at the end).
struct LandmarkSnapshot {
  int step = 0;
  std::vector<LandmarkEstimate> landmarks;
  // The tentative landmarks outside the state (Estimator::provisional_landmarks).
  std::vector<LandmarkEstimate> provisional;
};

// Where a simulated sighting really came from. Metrics only: never an estimator.
struct SightingTruth {
  bool clutter = false;  // a false sighting of nothing
  int landmark_id = -1;  // the landmark really seen (not clutter)
};

// The particles of a sample-based estimator at one step: at most
// kMaxRecordedSamples of them (every k-th, weights renormalized), for the pictures.
struct SampleSnapshot {
  int step = 0;
  std::vector<PoseSample> samples;
};
inline constexpr int kMaxRecordedSamples = 1000;

// A reference position (GPS) at t_s in the reference's own frame: sparse truth for a run
// without a true pose per step, scored after the best rigid alignment (metrics/alignment.hpp).
struct PositionFix {
  double t_s = 0.0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
};

// What one estimator produced over a run.
struct FilterTrack {
  std::string name;                         // "ekf", "ukf", ...
  std::vector<Pose2> mean;                  // one per step that ran, from step 0
  std::vector<Eigen::Matrix3d> pose_cov;    // same length as mean
  std::vector<LandmarkSnapshot> snapshots;  // ascending step; the last is the final map
  std::vector<int> first_seen_step;         // parallel to the final snapshot's landmarks
  TrackStatus status = TrackStatus::kOk;
  std::string reason;  // why it diverged
  int diverged_step = -1;
  double runtime_us_per_step = 0.0;  // estimator work only
  // Per step that ran (or empty when the estimator never reported an innovation): the
  // normalized innovation squared of the update's correction (Innovation::nis) and its
  // degrees of freedom, 2 per sighting applied; NaN and 0 at a step that corrected nothing.
  std::vector<double> nis;
  std::vector<int> nis_dof;
  // Particle filters: their particles every snapshot_every steps and at the last step run
  // (ascending step; empty for the Gaussian filters).
  std::vector<SampleSnapshot> samples;
  // Data association: the method's name, and per step that ran what the estimator
  // made of each sighting of the scan (Estimator::last_association; empty when not tracked).
  std::string association_method;
  // Estimator::landmark_ids_are_sighting_ordinals: the founder of every landmark is then the
  // sighting its id counts to (in scan order over the steps), whatever `association` says.
  bool landmark_ids_are_sighting_ordinals = false;
  std::vector<std::vector<SightingAssociation>> association;
  // JCBB: the steps at which the search ran out of its budget (jcbb_max_nodes) and kept the
  // best hypothesis found until then (for a particle filter: in any particle).
  int jcbb_budget_exhausted_steps = 0;
  // SLAM with pruning: the ids of the landmarks the estimator removed from its map
  // over the steps it ran (Estimator::removed_landmarks at the end).
  std::vector<int> removed_landmarks;
  // Smoothers: what the final solve reported (name, value); run_estimators moves them into
  // the record's parameters.
  std::vector<std::pair<std::string, std::string>> smoother_notes;
};

// The spine of the program: what went into the estimators and what came out, step by step.
// Simulation and replay produce it; metrics, renderers and the report only read it.
struct RunRecord {
  // What was run, for the report.
  std::string scenario_name;
  // What pictures and the report are headed with ("MRCLAM dataset 6, robot 2, SLAM"); empty:
  // the scenario name and the mode (see display_title).
  std::string title;
  std::string description;
  Problem problem = Problem::kSlam;
  std::uint64_t seed = 0;
  double dt_s = 0.0;
  double sensor_max_range_m = 0.0;
  std::string command_line;
  // Inputs as (label, value) rows for the report's parameter table.
  std::vector<std::pair<std::string, std::string>> parameters;

  std::vector<Landmark> true_landmarks;
  std::vector<Eigen::Vector2d> waypoints_m;

  // Per step k = 0..N: time, true pose (has_truth), command applied from k-1 to k, scan at k.
  bool has_truth = true;
  std::vector<double> t_s;
  std::vector<Pose2> true_pose;
  std::vector<Control> command;
  std::vector<Scan> scan;
  // Simulations: per step, the truth of each sighting of scan (same lengths). Empty for a
  // replay, whose sightings' truth is unknown.
  std::vector<std::vector<SightingTruth>> scan_truth;
  // Runs without a true pose per step (has_truth false) may carry sparse reference positions
  // instead, time ordered, within the steps' time span (Victoria Park's GPS).
  std::vector<PositionFix> reference_fixes;
  // The same fixes moved into the map frame for the pictures (by the inverse of one
  // estimator's alignment onto them), and what the legend calls them; empty: not drawn.
  std::vector<PositionFix> reference_fixes_drawn;
  std::string reference_label;

  std::vector<FilterTrack> filters;
  int snapshot_every = 1;  // steps between the filters' landmark snapshots

  int step_count() const { return static_cast<int>(t_s.size()); }
};

}  // namespace slamlab

namespace slamlab {

// The heading of the run's pictures: its title, or the scenario name when it has none.
const std::string& display_title(const RunRecord& record);

// The snapshot a picture of `step` shows: the latest one taken at or before it; null when
// there is none yet.
const LandmarkSnapshot* snapshot_at(const FilterTrack& track, int step);

// The particles a picture of `step` shows: those recorded at exactly that step, else the
// latest before it; null when there are none.
inline const SampleSnapshot* samples_at(const FilterTrack& track, int step) {
  const SampleSnapshot* found = nullptr;
  for (const SampleSnapshot& s : track.samples) {
    if (s.step > step) break;
    found = &s;
  }
  return found;
}

}  // namespace slamlab
