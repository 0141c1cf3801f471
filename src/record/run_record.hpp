#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/types.hpp"

namespace slamlab {

// The landmark estimates of one filter at one step (kept at frame steps and at the end).
struct LandmarkSnapshot {
  int step = 0;
  std::vector<LandmarkEstimate> landmarks;
};

// What one estimator produced over a run.
struct FilterTrack {
  std::string name;                        // "ekf", "ukf", ...
  std::vector<Pose2> mean;                 // one per step that ran, from step 0
  std::vector<Eigen::Matrix3d> pose_cov;   // same length as mean
  std::vector<LandmarkSnapshot> snapshots; // ascending step; the last is the final map
  std::vector<int> first_seen_step;        // parallel to the final snapshot's landmarks
  std::string status = "ok";               // "ok" or "diverged"
  std::string reason;                      // why it diverged
  int diverged_step = -1;
  double runtime_us_per_step = 0.0;        // estimator work only
};

// The spine of the program: what went into the estimators and what came out, step by step.
// Simulation and replay produce it; metrics, renderers and the report only read it.
struct RunRecord {
  // What was run, for the report.
  std::string scenario_name;
  std::string description;
  std::string mode;  // "localization" or "slam"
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
  std::vector<Observations> scan;

  std::vector<FilterTrack> filters;
  int snapshot_every = 1;  // steps between the filters' landmark snapshots

  int step_count() const { return static_cast<int>(t_s.size()); }
};

}  // namespace slamlab

namespace slamlab {

// The snapshot a picture of `step` shows: the latest one taken at or before it; null when
// there is none yet.
const LandmarkSnapshot* snapshot_at(const FilterTrack& track, int step);

}  // namespace slamlab
