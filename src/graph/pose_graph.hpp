#pragma once

// A 2-D pose-landmark graph and its maximum a posteriori solve (nonlinear least squares,
// Levenberg-Marquardt on the sparse normal equations, Ceres with SuiteSparse's Cholesky).
// Headers use Eigen only; Ceres stays inside the .cpp files.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace slamlab::graph {

// A pose (x [m], y [m], theta [rad]) in the world frame.
struct PoseNode {
  int id = 0;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
};

struct LandmarkNode {
  int id = 0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
};

// The pose `to` seen from `from`: delta = (R(theta_from)^T (p_to - p_from), theta_to -
// theta_from), with its information matrix (inverse covariance) on (dx, dy, dtheta).
struct OdometryEdge {
  int from = 0;
  int to = 0;
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

// A landmark seen from a pose: range-bearing z = (r [m], phi [rad]) as the simulated sensor
// gives it, or the landmark's position in the pose's frame (g2o's EDGE_SE2_XY).
struct LandmarkEdge {
  enum class Kind { kRangeBearing, kRelativeXY };
  Kind kind = Kind::kRangeBearing;
  int pose = 0;
  int landmark = 0;
  Eigen::Vector2d z = Eigen::Vector2d::Zero();
  Eigen::Matrix2d information = Eigen::Matrix2d::Identity();
};

// A Gaussian prior on one pose; without one, the graph's first pose is held fixed (the gauge).
struct PosePrior {
  int pose = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

struct PoseGraph {
  std::vector<PoseNode> poses;  // the first is the gauge when there is no prior
  std::vector<LandmarkNode> landmarks;
  std::vector<OdometryEdge> odometry;
  std::vector<LandmarkEdge> sightings;
  std::optional<PosePrior> prior;
};

enum class RobustLoss { kNone, kHuber, kCauchy };

// "none", "huber", "cauchy".
const char* robust_loss_name(RobustLoss loss);
// "none", or "huber:SCALE" / "cauchy:SCALE" (SCALE > 0, on the whitened residual's norm;
// "huber" alone: scale 1). False with the reason in *why for any other text.
bool parse_robust_loss(const std::string& text, RobustLoss* loss, double* scale, std::string* why);

struct SolveOptions {
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 1.0;  // on the whitened residual's norm (in standard deviations)
  int max_iterations = 100;
  // Convergence: relative change of the cost, of the step, and the gradient's max norm
  // (Ceres' defaults).
  double function_tolerance = 1e-6;
  double parameter_tolerance = 1e-8;
  double gradient_tolerance = 1e-10;
  // Marginal covariances of every pose and landmark (ceres::Covariance, sparse QR of the
  // Jacobian at the solution): the blocks of the inverse information matrix.
  bool covariances = true;
  // Only the last pose's covariance (with the landmarks'): what a filter-like step needs.
  bool last_pose_covariance_only = false;
};

struct SolveSummary {
  bool usable = false;  // the solution may be used (converged, or stopped at the iteration cap)
  bool converged = false;
  double initial_cost = 0.0;  // Ceres' cost: half the sum of squared whitened residuals
  double final_cost = 0.0;
  int iterations = 0;
  double time_s = 0.0;      // the solve alone, without the covariances
  std::string termination;  // Ceres' termination type and message
  bool covariance_ok = false;
  std::string covariance_message;
  int residual_count = 0;
  int parameter_count = 0;
};

// Covariances after a solve, parallel to graph.poses and graph.landmarks (empty where not
// asked for). A pose held fixed has zero covariance.
struct GraphCovariances {
  std::vector<std::optional<Eigen::Matrix3d>> poses;
  std::vector<std::optional<Eigen::Matrix2d>> landmarks;
};

// Checks the graph: ids unique across poses and landmarks, every edge's nodes present,
// information matrices symmetric positive definite and finite. False with the reason.
bool validate_graph(const PoseGraph& graph, std::string* why);

// Solves in place (graph->poses and graph->landmarks take the solution, headings wrapped to
// (-pi, pi]). Covariances into *covariances when not null and options.covariances. The graph
// must be valid (validate_graph).
SolveSummary solve_graph(PoseGraph* graph, const SolveOptions& options,
                         GraphCovariances* covariances = nullptr);

// Half the sum of squared whitened residuals at the graph's current values (no robust loss):
// the cost solve_graph reports for RobustLoss::kNone.
double graph_cost(const PoseGraph& graph);

// The factors' whitened residuals and their Jacobians (for the tests; the solver uses the same
// code). Residual e = U (h(x) - z), with U the upper Cholesky factor of the information
// (U^T U = information), angles wrapped.
Eigen::Vector3d odometry_residual(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                  const OdometryEdge& edge, Eigen::Matrix3d* J_from = nullptr,
                                  Eigen::Matrix3d* J_to = nullptr);
Eigen::Vector2d landmark_residual(const Eigen::Vector3d& pose, const Eigen::Vector2d& landmark_m,
                                  const LandmarkEdge& edge,
                                  Eigen::Matrix<double, 2, 3>* J_pose = nullptr,
                                  Eigen::Matrix2d* J_landmark = nullptr);

}  // namespace slamlab::graph
