#include "graph/pose_graph.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace slamlab::graph {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double angle_rad) {
  if (angle_rad > -kPi && angle_rad <= kPi) return angle_rad;
  double wrapped = std::remainder(angle_rad, 2.0 * kPi);
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

// U with U^T U = information (upper Cholesky factor): e^T I e = |U e|^2.
template <int N>
Eigen::Matrix<double, N, N> sqrt_information(const Eigen::Matrix<double, N, N>& information) {
  Eigen::LLT<Eigen::Matrix<double, N, N>> llt(information);
  return llt.matrixL().transpose();
}

// R(theta)^T and its derivative by theta.
void rotation_transpose(double theta, Eigen::Matrix2d* Rt, Eigen::Matrix2d* dRt) {
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  *Rt << c, s, -s, c;
  *dRt << -s, c, -c, -s;
}

Eigen::Vector3d odometry_error(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& z, Eigen::Matrix3d* J_a,
                               Eigen::Matrix3d* J_b) {
  Eigen::Matrix2d Rt, dRt;
  rotation_transpose(a(2), &Rt, &dRt);
  const Eigen::Vector2d dp = b.head<2>() - a.head<2>();
  Eigen::Vector3d e;
  e.head<2>() = Rt * dp - z.head<2>();
  e(2) = wrap(b(2) - a(2) - z(2));
  if (J_a) {
    J_a->setZero();
    J_a->block<2, 2>(0, 0) = -Rt;
    J_a->block<2, 1>(0, 2) = dRt * dp;
    (*J_a)(2, 2) = -1.0;
  }
  if (J_b) {
    J_b->setZero();
    J_b->block<2, 2>(0, 0) = Rt;
    (*J_b)(2, 2) = 1.0;
  }
  return e;
}

Eigen::Vector2d landmark_error(const Eigen::Vector3d& pose, const Eigen::Vector2d& m,
                               LandmarkEdge::Kind kind, const Eigen::Vector2d& z,
                               Eigen::Matrix<double, 2, 3>* J_pose, Eigen::Matrix2d* J_m) {
  const Eigen::Vector2d d = m - pose.head<2>();
  Eigen::Vector2d e;
  if (kind == LandmarkEdge::Kind::kRelativeXY) {
    Eigen::Matrix2d Rt, dRt;
    rotation_transpose(pose(2), &Rt, &dRt);
    e = Rt * d - z;
    if (J_pose) {
      J_pose->block<2, 2>(0, 0) = -Rt;
      J_pose->block<2, 1>(0, 2) = dRt * d;
    }
    if (J_m) *J_m = Rt;
    return e;
  }
  const double q = d.squaredNorm();
  const double r = std::sqrt(q);
  e << r - z(0), wrap(std::atan2(d(1), d(0)) - pose(2) - z(1));
  if (J_pose) {
    *J_pose << -d(0) / r, -d(1) / r, 0.0,  //
        d(1) / q, -d(0) / q, -1.0;
  }
  if (J_m) {
    *J_m << d(0) / r, d(1) / r,  //
        -d(1) / q, d(0) / q;
  }
  return e;
}

class OdometryCost final : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  explicit OdometryCost(const OdometryEdge& edge) : edge_(edge) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> a(parameters[0]);
    const Eigen::Map<const Eigen::Vector3d> b(parameters[1]);
    Eigen::Matrix3d J_a, J_b;
    const bool want = jacobians != nullptr;
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = odometry_residual(a, b, edge_, want ? &J_a : nullptr, want ? &J_b : nullptr);
    if (want && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j0(jacobians[0]);
      j0 = J_a;
    }
    if (want && jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j1(jacobians[1]);
      j1 = J_b;
    }
    return std::isfinite(residuals[0] + residuals[1] + residuals[2]);
  }

 private:
  OdometryEdge edge_;
};

class LandmarkCost final : public ceres::SizedCostFunction<2, 3, 2> {
 public:
  explicit LandmarkCost(const LandmarkEdge& edge) : edge_(edge) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> pose(parameters[0]);
    const Eigen::Map<const Eigen::Vector2d> m(parameters[1]);
    Eigen::Matrix<double, 2, 3> J_pose;
    Eigen::Matrix2d J_m;
    const bool want = jacobians != nullptr;
    Eigen::Map<Eigen::Vector2d> r(residuals);
    r = landmark_residual(pose, m, edge_, want ? &J_pose : nullptr, want ? &J_m : nullptr);
    if (want && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j0(jacobians[0]);
      j0 = J_pose;
    }
    if (want && jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>> j1(jacobians[1]);
      j1 = J_m;
    }
    // A landmark on top of its pose has no bearing: refuse the step rather than divide by 0.
    return std::isfinite(residuals[0] + residuals[1]) &&
           (!want || std::isfinite(J_pose.sum() + J_m.sum()));
  }

 private:
  LandmarkEdge edge_;
};

class PriorCost final : public ceres::SizedCostFunction<3, 3> {
 public:
  explicit PriorCost(const PosePrior& prior)
      : mean_(prior.mean), U_(sqrt_information<3>(prior.information)) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> x(parameters[0]);
    Eigen::Vector3d e = x - mean_;
    e(2) = wrap(e(2));
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = U_ * e;
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j0(jacobians[0]);
      j0 = U_;
    }
    return true;
  }

 private:
  Eigen::Vector3d mean_;
  Eigen::Matrix3d U_;
};

template <int N>
bool information_ok(const Eigen::Matrix<double, N, N>& information) {
  if (!information.allFinite()) return false;
  if ((information - information.transpose()).cwiseAbs().maxCoeff() >
      1e-9 * information.cwiseAbs().maxCoeff()) {
    return false;
  }
  Eigen::LLT<Eigen::Matrix<double, N, N>> llt(information);
  return llt.info() == Eigen::Success;
}

ceres::LossFunction* make_loss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(scale);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

}  // namespace

const char* robust_loss_name(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
    case RobustLoss::kNone:
      break;
  }
  return "none";
}

bool parse_robust_loss(const std::string& text, RobustLoss* loss, double* scale, std::string* why) {
  const std::size_t colon = text.find(':');
  const std::string name = text.substr(0, colon);
  double value = 1.0;
  if (colon != std::string::npos) {
    const std::string number = text.substr(colon + 1);
    std::size_t used = 0;
    try {
      value = std::stod(number, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (number.empty() || used != number.size() || !std::isfinite(value) || value <= 0.0) {
      if (why) *why = "robust loss scale must be a positive number, got '" + number + "'";
      return false;
    }
  }
  if (name == "none" && colon == std::string::npos) {
    *loss = RobustLoss::kNone;
  } else if (name == "huber") {
    *loss = RobustLoss::kHuber;
  } else if (name == "cauchy") {
    *loss = RobustLoss::kCauchy;
  } else {
    if (why) *why = "robust loss must be none, huber[:SCALE] or cauchy[:SCALE], got '" + text + "'";
    return false;
  }
  *scale = value;
  return true;
}

Eigen::Vector3d odometry_residual(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                  const OdometryEdge& edge, Eigen::Matrix3d* J_from,
                                  Eigen::Matrix3d* J_to) {
  const Eigen::Matrix3d U = sqrt_information<3>(edge.information);
  const Eigen::Vector3d e = odometry_error(from, to, edge.delta, J_from, J_to);
  if (J_from) *J_from = U * *J_from;
  if (J_to) *J_to = U * *J_to;
  return U * e;
}

Eigen::Vector2d landmark_residual(const Eigen::Vector3d& pose, const Eigen::Vector2d& landmark_m,
                                  const LandmarkEdge& edge, Eigen::Matrix<double, 2, 3>* J_pose,
                                  Eigen::Matrix2d* J_landmark) {
  const Eigen::Matrix2d U = sqrt_information<2>(edge.information);
  const Eigen::Vector2d e = landmark_error(pose, landmark_m, edge.kind, edge.z, J_pose, J_landmark);
  if (J_pose) *J_pose = U * *J_pose;
  if (J_landmark) *J_landmark = U * *J_landmark;
  return U * e;
}

bool validate_graph(const PoseGraph& graph, std::string* why) {
  auto refuse = [why](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  std::unordered_set<int> pose_ids, landmark_ids;
  for (const PoseNode& p : graph.poses) {
    if (!p.pose.allFinite()) return refuse("pose " + std::to_string(p.id) + " is not finite");
    if (!pose_ids.insert(p.id).second) return refuse("pose id " + std::to_string(p.id) + " twice");
  }
  for (const LandmarkNode& l : graph.landmarks) {
    if (!l.position_m.allFinite()) {
      return refuse("landmark " + std::to_string(l.id) + " is not finite");
    }
    if (pose_ids.count(l.id) || !landmark_ids.insert(l.id).second) {
      return refuse("landmark id " + std::to_string(l.id) + " is already used");
    }
  }
  if (graph.poses.empty()) return refuse("the graph has no pose");
  for (const OdometryEdge& e : graph.odometry) {
    const std::string name =
        "odometry edge " + std::to_string(e.from) + " -> " + std::to_string(e.to);
    if (!pose_ids.count(e.from) || !pose_ids.count(e.to) || e.from == e.to) {
      return refuse(name + " joins poses that are not in the graph");
    }
    if (!e.delta.allFinite()) return refuse(name + ": the measurement is not finite");
    if (!information_ok<3>(e.information)) {
      return refuse(name + ": the information matrix is not symmetric positive definite");
    }
  }
  for (const LandmarkEdge& e : graph.sightings) {
    const std::string name =
        "landmark edge " + std::to_string(e.pose) + " -> " + std::to_string(e.landmark);
    if (!pose_ids.count(e.pose) || !landmark_ids.count(e.landmark)) {
      return refuse(name + " joins nodes that are not in the graph");
    }
    if (!e.z.allFinite()) return refuse(name + ": the measurement is not finite");
    if (!information_ok<2>(e.information)) {
      return refuse(name + ": the information matrix is not symmetric positive definite");
    }
  }
  if (graph.prior) {
    if (!pose_ids.count(graph.prior->pose)) return refuse("the prior's pose is not in the graph");
    if (!graph.prior->mean.allFinite() || !information_ok<3>(graph.prior->information)) {
      return refuse("the prior must have a finite mean and a positive definite information");
    }
  }
  return true;
}

double graph_cost(const PoseGraph& graph) {
  std::unordered_map<int, const PoseNode*> poses;
  std::unordered_map<int, const LandmarkNode*> landmarks;
  for (const PoseNode& p : graph.poses) poses[p.id] = &p;
  for (const LandmarkNode& l : graph.landmarks) landmarks[l.id] = &l;
  double sum = 0.0;
  for (const OdometryEdge& e : graph.odometry) {
    sum += odometry_residual(poses.at(e.from)->pose, poses.at(e.to)->pose, e).squaredNorm();
  }
  for (const LandmarkEdge& e : graph.sightings) {
    sum += landmark_residual(poses.at(e.pose)->pose, landmarks.at(e.landmark)->position_m, e)
               .squaredNorm();
  }
  if (graph.prior) {
    Eigen::Vector3d e = poses.at(graph.prior->pose)->pose - graph.prior->mean;
    e(2) = wrap(e(2));
    sum += e.dot(graph.prior->information * e);
  }
  return 0.5 * sum;
}

SolveSummary solve_graph(PoseGraph* graph, const SolveOptions& options,
                         GraphCovariances* covariances) {
  SolveSummary out;
  std::unordered_map<int, std::size_t> pose_index, landmark_index;
  for (std::size_t i = 0; i < graph->poses.size(); ++i) pose_index[graph->poses[i].id] = i;
  for (std::size_t i = 0; i < graph->landmarks.size(); ++i) {
    landmark_index[graph->landmarks[i].id] = i;
  }
  // Every parameter block in one buffer, poses then landmarks in the graph's order: Ceres
  // orders blocks by their addresses in places (the covariance), so blocks in two vectors
  // placed wherever the allocator put them gave results that differed in the last bits with
  // the program's allocation history (a run and its log replay, the CLI and Python).
  const std::size_t pose_count = graph->poses.size();
  std::vector<double> values(3 * pose_count + 2 * graph->landmarks.size());
  for (std::size_t i = 0; i < pose_count; ++i) {
    Eigen::Map<Eigen::Vector3d>{&values[3 * i]} = graph->poses[i].pose;
  }
  for (std::size_t i = 0; i < graph->landmarks.size(); ++i) {
    Eigen::Map<Eigen::Vector2d>{&values[3 * pose_count + 2 * i]} = graph->landmarks[i].position_m;
  }
  auto pose_block = [&](std::size_t i) { return &values[3 * i]; };
  auto landmark_block = [&](std::size_t i) { return &values[3 * pose_count + 2 * i]; };
  auto pose_ptr = [&](int id) { return pose_block(pose_index.at(id)); };
  auto landmark_ptr = [&](int id) { return landmark_block(landmark_index.at(id)); };
  auto copy_back = [&] {
    for (std::size_t i = 0; i < pose_count; ++i) {
      graph->poses[i].pose = Eigen::Map<const Eigen::Vector3d>(pose_block(i));
    }
    for (std::size_t i = 0; i < graph->landmarks.size(); ++i) {
      graph->landmarks[i].position_m = Eigen::Map<const Eigen::Vector2d>(landmark_block(i));
    }
  };

  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
  for (std::size_t i = 0; i < pose_count; ++i) problem.AddParameterBlock(pose_block(i), 3);
  for (std::size_t i = 0; i < graph->landmarks.size(); ++i) {
    problem.AddParameterBlock(landmark_block(i), 2);
  }
  for (const OdometryEdge& e : graph->odometry) {
    problem.AddResidualBlock(new OdometryCost(e), make_loss(options.loss, options.loss_scale),
                             pose_ptr(e.from), pose_ptr(e.to));
  }
  for (const LandmarkEdge& e : graph->sightings) {
    problem.AddResidualBlock(new LandmarkCost(e), make_loss(options.loss, options.loss_scale),
                             pose_ptr(e.pose), landmark_ptr(e.landmark));
  }
  if (graph->prior) {
    problem.AddResidualBlock(new PriorCost(*graph->prior), nullptr, pose_ptr(graph->prior->pose));
  } else {
    problem.SetParameterBlockConstant(pose_block(0));
  }

  ceres::Solver::Options solver;
  solver.minimizer_type = ceres::TRUST_REGION;
  solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.num_threads = 1;  // same input, same bits
  // Steps that raise the cost a little are taken when they lead on: on the Victoria Park
  // graph from chained odometry, 169 iterations to a cost of 295,358 instead of 194 to 323,203.
  solver.use_nonmonotonic_steps = true;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);

  out.usable = summary.IsSolutionUsable();
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  // Ceres counts the evaluation at the start as iteration 0.
  out.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  out.time_s = summary.total_time_in_seconds;
  out.termination = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " +
                    summary.message;
  out.residual_count = summary.num_residuals;
  out.parameter_count = summary.num_parameters;
  copy_back();
  for (PoseNode& p : graph->poses) p.pose(2) = wrap(p.pose(2));
  if (!out.usable || !covariances || !options.covariances) return out;

  std::vector<std::pair<const double*, const double*>> blocks;
  const std::size_t first_pose = options.last_pose_covariance_only ? graph->poses.size() - 1 : 0;
  for (std::size_t i = first_pose; i < graph->poses.size(); ++i) {
    blocks.emplace_back(pose_block(i), pose_block(i));
  }
  for (std::size_t i = 0; i < graph->landmarks.size(); ++i) {
    blocks.emplace_back(landmark_block(i), landmark_block(i));
  }
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::SPARSE_QR;
  cov_options.num_threads = 1;
  ceres::Covariance covariance(cov_options);
  covariances->poses.assign(graph->poses.size(), std::nullopt);
  covariances->landmarks.assign(graph->landmarks.size(), std::nullopt);
  if (!covariance.Compute(blocks, &problem)) {
    out.covariance_message = "the information matrix is rank deficient at the solution";
    return out;
  }
  for (std::size_t i = first_pose; i < graph->poses.size(); ++i) {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> c;
    const double* block = pose_block(i);
    covariance.GetCovarianceBlock(block, block, c.data());
    covariances->poses[i] = c;
  }
  for (std::size_t i = 0; i < graph->landmarks.size(); ++i) {
    Eigen::Matrix<double, 2, 2, Eigen::RowMajor> c;
    const double* block = landmark_block(i);
    covariance.GetCovarianceBlock(block, block, c.data());
    covariances->landmarks[i] = c;
  }
  out.covariance_ok = true;
  return out;
}

}  // namespace slamlab::graph
