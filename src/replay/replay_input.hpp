#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/estimator.hpp"
#include "core/types.hpp"
#include "record/run_record.hpp"

namespace slamlab {

// A velocity command issued at t_s and held until the next one (zero-order hold).
struct ControlEvent {
  double t_s = 0.0;
  Control u;
};

// One range-bearing sighting taken at t_s. Sightings with the same time form one scan.
struct SightingEvent {
  double t_s = 0.0;
  Sighting z;
  // Where the sighting really came from, when the source knows (a simulated run's log).
  std::optional<SightingTruth> truth;
};

// A true pose (Vicon, or a simulator's) at t_s.
struct TruthSample {
  double t_s = 0.0;
  Pose2 pose = Pose2::Zero();
};

// Recorded robot data, whatever file it came from (MRCLAM, a slamlab log): what the
// replay loop needs. Every event list is sorted by time; events with equal times keep the
// order of the file. Times are in seconds from time_origin_s.
struct ReplayInput {
  std::string name;            // e.g. "mrclam6-robot3"; for the report and metrics.json
  std::string title;           // e.g. "MRCLAM dataset 6, robot 3"; empty: the name
  std::string source_path;     // folder or file it was read from
  double time_origin_s = 0.0;  // what t = 0 is (MRCLAM: Unix time of the start)
  std::vector<ControlEvent> controls;
  std::vector<SightingEvent> sightings;     // landmark sightings only
  std::vector<TruthSample> truth;           // may be empty
  std::vector<PositionFix> position_fixes;  // sparse reference positions (GPS); may be empty
  // How the vehicle moves under its controls; null: the unicycle.
  std::shared_ptr<const MotionModel> motion;
  std::vector<Landmark> landmarks;  // the map (known map / map truth); may be empty
  std::optional<double> end_s;      // the end of the last command's hold, when the file says

  // What a slamlab log may carry so that its replay reproduces the run it came from.
  std::optional<Problem> problem;
  std::optional<std::uint64_t> seed;  // the run's seed: the estimators' random numbers
  std::optional<Pose2> initial_pose;
  std::optional<Eigen::Matrix3d> initial_cov;
  std::optional<NoiseModel> noise;
  std::optional<UnscentedParams> unscented;
  std::vector<std::string> filters;              // the estimators the run ran, in order
  std::optional<double> sensor_max_range_m;      // the sensor's reach
  std::optional<double> dt_s;                    // the run's nominal time step
  std::vector<Eigen::Vector2d> waypoints_m;      // the path the robot was sent along (drawn)
  std::optional<AssociationParams> association;  // its method: of every estimator not below
  std::vector<std::pair<std::string, AssociationMethod>> association_by_estimator;
  std::optional<ParticleParams> particles;
  std::optional<ProvisionalParams> provisional;  // tentative landmarks (SLAM)
  std::optional<InnovationGateParams> innovation_gate;

  // How the reader dealt with the file's quirks, as (label, value) rows for the report.
  std::vector<std::pair<std::string, std::string>> notes;
};

}  // namespace slamlab
