#pragma once

// A synthetic run record and its metrics for renderer tests and the benchmark: a robot
// drives a rectangle of waypoints among landmarks; the "estimates" are the truth plus
// smooth, deterministic offsets (no random numbers, so pictures are stable everywhere).

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/estimator_registry.hpp"
#include "metrics/metrics.hpp"
#include "record/run_record.hpp"

namespace slamlab::fake {

struct FakeRunOptions {
  int steps = 400;
  Problem problem = Problem::kSlam;
  std::vector<std::string> filters = {"ekf", "ukf"};
  double sensor_range_m = 4.0;
};

inline RunRecord fake_run(const FakeRunOptions& o = {}) {
  RunRecord r;
  r.scenario_name = "fake-square";
  r.description = "A synthetic square drive among eight landmarks, for renderer tests.";
  r.problem = o.problem;
  r.seed = 7;
  r.dt_s = 0.1;
  r.sensor_max_range_m = o.sensor_range_m;
  r.command_line = "slamlab run scenarios/fake-square.json --out out/fake";
  r.parameters = {{"landmarks", "8"},
                  {"initial pose", "[0, 0, 0]"},
                  {"R", "diag(0.01, 0.01, 0.005)^2"},
                  {"Q", "diag(0.05 m, 0.01 rad)^2"},
                  {"M", "diag(0.02, 0.01)^2"},
                  {"Sigma_0", "0"},
                  {"path", "4 waypoints, 1 loop"},
                  {"duration", "40 s"},
                  {"problem type", problem_name(o.problem)},
                  {"estimators", "ekf, ukf"}};
  const double lm[8][2] = {{-1, -1}, {3, -1.5}, {7, -1}, {8.5, 3},
                           {7, 7},   {3, 7.5},  {-1, 7}, {-1.5, 3}};
  for (int i = 0; i < 8; ++i) r.true_landmarks.push_back({i + 1, lm[i][0], lm[i][1], 0});
  r.waypoints_m = {{0, 0}, {6, 0}, {6, 6}, {0, 6}, {0, 0}};
  // Truth: walk the square at constant speed, perimeter 24 m.
  for (int k = 0; k < o.steps; ++k) {
    const double s = 24.0 * k / (o.steps - 1);
    const int side = std::min(3, static_cast<int>(s / 6.0));
    const double u = s - 6.0 * side;
    const Eigen::Vector2d a = r.waypoints_m[static_cast<std::size_t>(side)];
    const Eigen::Vector2d b = r.waypoints_m[static_cast<std::size_t>(side + 1)];
    const Eigen::Vector2d p = a + (b - a) * (u / 6.0);
    const double heading = std::atan2((b - a).y(), (b - a).x());
    r.t_s.push_back(r.dt_s * k);
    r.true_pose.push_back(Pose2(p.x(), p.y(), heading));
    r.command.push_back({0.6, 0.0});
    Scan scan;
    for (const Landmark& l : r.true_landmarks) {
      const Eigen::Vector2d d(l.x_m - p.x(), l.y_m - p.y());
      if (d.norm() <= o.sensor_range_m) {
        scan.push_back(
            {l.id, d.norm(), std::remainder(std::atan2(d.y(), d.x()) - heading, 2 * M_PI), 0});
      }
    }
    r.scan.push_back(scan);
  }
  for (std::size_t f = 0; f < o.filters.size(); ++f) {
    FilterTrack t;
    t.name = o.filters[f];
    const double amp = 0.08 * (1.0 + static_cast<double>(f));
    std::vector<int> first_seen(8, -1);
    for (int k = 0; k < o.steps; ++k) {
      const Pose2& x = r.true_pose[static_cast<std::size_t>(k)];
      const double ph = 0.05 * k + static_cast<double>(f);
      t.mean.push_back(x +
                       Pose2(amp * std::sin(ph), amp * std::cos(0.7 * ph), 0.02 * std::sin(ph)));
      const double sx = 0.03 + 0.05 * (1 + std::sin(0.01 * k)),
                   sy = 0.03 + 0.04 * (1 + std::cos(0.013 * k));
      Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
      P(0, 0) = sx * sx;
      P(1, 1) = sy * sy;
      P(0, 1) = P(1, 0) = 0.3 * sx * sy;
      P(2, 2) = 0.01 * 0.01;
      t.pose_cov.push_back(P);
      for (const Sighting& z : r.scan[static_cast<std::size_t>(k)]) {
        if (first_seen[static_cast<std::size_t>(z.landmark_id - 1)] < 0)
          first_seen[static_cast<std::size_t>(z.landmark_id - 1)] = k;
      }
      if (o.problem == Problem::kSlam && (k % 10 == 0 || k == o.steps - 1)) {
        LandmarkSnapshot snap;
        snap.step = k;
        for (int i = 0; i < 8; ++i) {
          if (first_seen[static_cast<std::size_t>(i)] < 0) continue;
          LandmarkEstimate e;
          e.id = i + 1;
          const double shrink =
              1.0 / std::sqrt(1.0 + 0.05 * (k - first_seen[static_cast<std::size_t>(i)]));
          e.mean_m = Eigen::Vector2d(lm[i][0], lm[i][1]) +
                     Eigen::Vector2d(0.1, -0.05 * (1.0 + static_cast<double>(f))) * shrink;
          e.cov_m2 = Eigen::Matrix2d::Identity() * 0.04 * shrink * shrink;
          e.cov_m2(0, 1) = e.cov_m2(1, 0) = 0.01 * shrink * shrink;
          e.observations = 1 + (k - first_seen[static_cast<std::size_t>(i)]) / 2;
          snap.landmarks.push_back(e);
        }
        t.snapshots.push_back(snap);
      }
    }
    if (o.problem == Problem::kSlam) {
      for (const LandmarkEstimate& e : t.snapshots.back().landmarks)
        t.first_seen_step.push_back(first_seen[static_cast<std::size_t>(e.id - 1)]);
    }
    t.runtime_us_per_step = 3.5 + static_cast<double>(f);
    r.filters.push_back(t);
  }
  return r;
}

// The metrics of the fake record, by the same code as a real run's.
inline std::vector<FilterMetrics> fake_metrics(const RunRecord& r) {
  std::vector<FilterMetrics> all;
  for (const FilterTrack& t : r.filters) all.push_back(compute_metrics(r, t));
  return all;
}

}  // namespace slamlab::fake
