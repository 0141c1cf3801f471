#include "core/graph_slam.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"
#include "graph/graph_file.hpp"
#include "graph/pose_graph.hpp"

namespace slamlab {
namespace {

// a (+) d and its Jacobians with respect to a and d.
Pose2 compose(const Pose2& a, const Pose2& d, Eigen::Matrix3d* J_a = nullptr,
              Eigen::Matrix3d* J_d = nullptr) {
  const double c = std::cos(a(2));
  const double s = std::sin(a(2));
  Pose2 out(a(0) + c * d(0) - s * d(1), a(1) + s * d(0) + c * d(1), wrap_angle(a(2) + d(2)));
  if (J_a) *J_a << 1.0, 0.0, -s * d(0) - c * d(1), 0.0, 1.0, c * d(0) - s * d(1), 0.0, 0.0, 1.0;
  if (J_d) *J_d << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return out;
}

Eigen::Matrix3d propagate(const Pose2& a, const Eigen::Matrix3d& cov_a, const Pose2& d,
                          const Eigen::Matrix3d& cov_d) {
  Eigen::Matrix3d J_a, J_d;
  compose(a, d, &J_a, &J_d);
  return J_a * cov_a * J_a.transpose() + J_d * cov_d * J_d.transpose();
}

graph::RobustLoss loss_of(GraphParams::Loss loss) {
  switch (loss) {
    case GraphParams::Loss::kHuber:
      return graph::RobustLoss::kHuber;
    case GraphParams::Loss::kCauchy:
      return graph::RobustLoss::kCauchy;
    case GraphParams::Loss::kNone:
      break;
  }
  return graph::RobustLoss::kNone;
}

// The control noise M gives a rank-2 covariance of the 3-D step (one step moves along an
// arc); this floor keeps the odometry factor's information finite when R is zero.
constexpr double kStepVarianceFloor = 1e-10;

}  // namespace

// Where a step's estimate comes from: the pose node before it and the motion since.
struct StepLink {
  int node = 0;
  Pose2 delta = Pose2::Zero();
  Eigen::Matrix3d delta_cov = Eigen::Matrix3d::Zero();
};

struct GraphSlam::State {
  graph::PoseGraph graph;
  std::vector<Eigen::Matrix3d> pose_cov;      // per pose node: last solve's marginal or propagated
  std::vector<Eigen::Matrix2d> landmark_cov;  // per landmark node
  std::vector<int> landmark_sensor_id;        // per landmark node
  std::vector<int> landmark_observations;     // per landmark node
  std::unordered_map<int, std::size_t> landmark_by_sensor_id;
  int next_node_id = 0;
  Pose2 delta = Pose2::Zero();  // the motion since the last pose node, in its frame
  Eigen::Matrix3d delta_cov = Eigen::Matrix3d::Zero();
  bool moved = false;  // predict was called since the last pose node
  std::vector<StepLink> steps;
  int updates = 0;
};

bool graph_setup_valid(const EstimatorSetup& setup, std::string* why) {
  if (!setup.graph.is_valid(why)) return false;
  if (setup.association.method != AssociationMethod::kKnown) {
    if (why) *why = "graph uses the sensor's identities only (association method known)";
    return false;
  }
  return true;
}

GraphSlam::GraphSlam(const EstimatorSetup& setup)
    : setup_(setup), state_(std::make_unique<State>()) {
  State& s = *state_;
  s.graph.poses.push_back({s.next_node_id++, setup.initial_pose});
  s.pose_cov.push_back(setup.initial_cov);
  Eigen::LLT<Eigen::Matrix3d> llt(setup.initial_cov);
  if (llt.info() == Eigen::Success && setup.initial_cov.allFinite()) {
    s.graph.prior = graph::PosePrior{0, setup.initial_pose, setup.initial_cov.inverse()};
  }  // else the first pose is held where the setup puts it (the map's origin)
}

GraphSlam::~GraphSlam() = default;

std::string GraphSlam::g2o_text() const { return graph::format_g2o(state_->graph); }

int GraphSlam::pose_node_count() const { return static_cast<int>(state_->graph.poses.size()); }

Status GraphSlam::predict(const Control& u, double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s >= 0.0 && std::isfinite(u.v_mps) &&
        std::isfinite(u.omega_radps))) {
    return Status::failure("graph predict: control or time step not finite");
  }
  State& s = *state_;
  Eigen::Matrix3d G;
  Eigen::Matrix<double, 3, 2> V;
  // Both models are the same in every frame (rigid motions commute with them), so the step
  // is taken in the last node's frame.
  const Pose2 next = setup_.motion->step(s.delta, u, dt_s, &G, &V);
  // R is on the world's (x, y, theta); the step is in the last node's frame.
  const double c = std::cos(s.graph.poses.back().pose(2));
  const double sn = std::sin(s.graph.poses.back().pose(2));
  Eigen::Matrix3d to_node;
  to_node << c, sn, 0.0, -sn, c, 0.0, 0.0, 0.0, 1.0;
  s.delta_cov = G * s.delta_cov * G.transpose() + V * setup_.noise.control_cov * V.transpose() +
                to_node * setup_.noise.process_cov * to_node.transpose();
  s.delta = next;
  s.moved = true;
  if (!s.delta_cov.allFinite()) return Status::failure("graph predict: step covariance not finite");
  return Status::ok();
}

Status GraphSlam::update(const Scan& scan) {
  State& s = *state_;
  association_.clear();
  if (!scan.empty() && s.moved) {
    const std::size_t last = s.graph.poses.size() - 1;
    Eigen::Matrix3d step_cov = s.delta_cov;
    step_cov.diagonal().array() += kStepVarianceFloor;
    Eigen::LLT<Eigen::Matrix3d> llt(step_cov);
    if (llt.info() != Eigen::Success) {
      return Status::failure("graph update: odometry covariance not positive definite");
    }
    const int id = s.next_node_id++;
    const Pose2 pose = compose(s.graph.poses[last].pose, s.delta);
    s.graph.odometry.push_back(
        {s.graph.poses[last].id, id, s.delta, llt.solve(Eigen::Matrix3d::Identity())});
    s.pose_cov.push_back(
        propagate(s.graph.poses[last].pose, s.pose_cov[last], s.delta, s.delta_cov));
    s.graph.poses.push_back({id, pose});
    s.delta.setZero();
    s.delta_cov.setZero();
    s.moved = false;
  }
  if (!scan.empty()) {
    const std::size_t node = s.graph.poses.size() - 1;
    const Pose2& pose = s.graph.poses[node].pose;
    const Eigen::Matrix2d Q = setup_.noise.sensor_cov;
    Eigen::LLT<Eigen::Matrix2d> q_llt(Q);
    if (q_llt.info() != Eigen::Success) {
      return Status::failure("graph update: sensor covariance Q not positive definite");
    }
    const Eigen::Matrix2d information = q_llt.solve(Eigen::Matrix2d::Identity());
    for (const Sighting& z : scan) {
      const Eigen::Vector2d zv(z.range_m, z.bearing_rad);
      if (!(zv.allFinite() && z.range_m > 0.0)) {
        association_.push_back({SightingAssociation::Kind::kRejected, -1});
        continue;
      }
      auto it = s.landmark_by_sensor_id.find(z.landmark_id);
      SightingAssociation::Kind kind = SightingAssociation::Kind::kMatched;
      if (it == s.landmark_by_sensor_id.end()) {
        Eigen::Matrix<double, 2, 3> J_pose;
        Eigen::Matrix2d J_z;
        const Eigen::Vector2d m = landmark_from_sighting(pose, zv, &J_pose, &J_z);
        s.graph.landmarks.push_back({s.next_node_id++, m});
        s.landmark_cov.push_back(J_pose * s.pose_cov[node] * J_pose.transpose() +
                                 J_z * Q * J_z.transpose());
        s.landmark_sensor_id.push_back(z.landmark_id);
        s.landmark_observations.push_back(0);
        it = s.landmark_by_sensor_id.emplace(z.landmark_id, s.graph.landmarks.size() - 1).first;
        kind = SightingAssociation::Kind::kNewLandmark;
      }
      const std::size_t l = it->second;
      ++s.landmark_observations[l];
      s.graph.sightings.push_back({graph::LandmarkEdge::Kind::kRangeBearing, s.graph.poses[node].id,
                                   s.graph.landmarks[l].id, zv, information});
      association_.push_back({kind, z.landmark_id});
    }
  }
  s.steps.push_back({static_cast<int>(s.graph.poses.size()) - 1, s.delta, s.delta_cov});
  ++s.updates;
  const int every = setup_.graph.resolve_every;
  if (every > 0 && s.updates % every == 0 && !s.graph.sightings.empty()) {
    return solve(false, nullptr);
  }
  return Status::ok();
}

Status GraphSlam::solve(bool all_covariances,
                        std::vector<std::pair<std::string, std::string>>* notes) {
  State& s = *state_;
  graph::SolveOptions options;
  options.loss = loss_of(setup_.graph.loss);
  options.loss_scale = setup_.graph.loss_scale;
  options.max_iterations = setup_.graph.max_iterations;
  // To the minimum, not near it: a run's graph is small, and Ceres' default relative cost
  // change (1e-6) stops while the map still moves by a fraction of its error.
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.covariances = true;
  options.last_pose_covariance_only = !all_covariances;
  graph::GraphCovariances cov;
  const graph::SolveSummary summary = graph::solve_graph(&s.graph, options, &cov);
  ++solves_;
  if (!summary.usable) return Status::failure("graph solve failed: " + summary.termination);
  if (!summary.covariance_ok) {
    return Status::failure("graph marginal covariances: " + summary.covariance_message);
  }
  for (std::size_t i = 0; i < cov.poses.size(); ++i) {
    if (cov.poses[i]) s.pose_cov[i] = *cov.poses[i];
  }
  for (std::size_t i = 0; i < cov.landmarks.size(); ++i) {
    if (cov.landmarks[i]) s.landmark_cov[i] = *cov.landmarks[i];
  }
  if (notes) {
    char buffer[64];
    auto note = [&](const char* name, const char* format, double value) {
      std::snprintf(buffer, sizeof buffer, format, value);
      notes->emplace_back(std::string("graph: ") + name, buffer);
    };
    note("pose nodes", "%.0f", static_cast<double>(s.graph.poses.size()));
    note("landmark nodes", "%.0f", static_cast<double>(s.graph.landmarks.size()));
    note("initial cost", "%.6g", summary.initial_cost);
    note("final cost", "%.6g", summary.final_cost);
    note("iterations", "%.0f", static_cast<double>(summary.iterations));
    notes->emplace_back("graph: termination", summary.termination);
  }
  return Status::ok();
}

Pose2 GraphSlam::pose_mean() const {
  return compose(state_->graph.poses.back().pose, state_->delta);
}

Eigen::Matrix3d GraphSlam::pose_covariance() const {
  const State& s = *state_;
  return propagate(s.graph.poses.back().pose, s.pose_cov.back(), s.delta, s.delta_cov);
}

std::vector<LandmarkEstimate> GraphSlam::landmarks() const {
  const State& s = *state_;
  std::vector<LandmarkEstimate> out;
  out.reserve(s.graph.landmarks.size());
  for (std::size_t i = 0; i < s.graph.landmarks.size(); ++i) {
    out.push_back({s.landmark_sensor_id[i], s.graph.landmarks[i].position_m, s.landmark_cov[i],
                   s.landmark_observations[i]});
  }
  return out;
}

int GraphSlam::landmark_count() const { return static_cast<int>(state_->graph.landmarks.size()); }

std::optional<SmoothedEstimate> GraphSlam::finish(Status* status) {
  SmoothedEstimate out;
  *status = Status::ok();
  if (!state_->graph.sightings.empty() || !state_->graph.odometry.empty()) {
    *status = solve(true, &out.notes);
    if (!*status) return std::nullopt;
  }
  const State& s = *state_;
  out.mean.reserve(s.steps.size());
  out.pose_cov.reserve(s.steps.size());
  for (const StepLink& link : s.steps) {
    const auto node = static_cast<std::size_t>(link.node);
    const Pose2& base = s.graph.poses[node].pose;
    out.mean.push_back(compose(base, link.delta));
    out.pose_cov.push_back(propagate(base, s.pose_cov[node], link.delta, link.delta_cov));
  }
  out.landmarks = landmarks();
  return out;
}

}  // namespace slamlab
