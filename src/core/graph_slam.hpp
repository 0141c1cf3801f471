#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/estimator.hpp"

namespace slamlab {

// Whether `graph` can run with this setup (its GraphParams, and known identities: the
// smoother does not associate); why says what is refused.
bool graph_setup_valid(const EstimatorSetup& setup, std::string* why);

// The smoother: full SLAM by nonlinear least squares over every scan's pose and every
// landmark (src/graph, Ceres). predict accumulates the motion since the last scan's pose and
// its covariance (motion model, control noise M, process noise R); a scan with sightings
// adds a pose node, the odometry factor and one range-bearing factor per sighting (known
// identities). So the graph has one pose per scan with sightings, not per control step.
// Every GraphParams::resolve_every steps the graph so far is re-solved; finish() solves it
// once more, with the marginal covariances of every pose and landmark, and gives the
// smoothed estimate of every step.
class GraphSlam final : public Estimator {
 public:
  explicit GraphSlam(const EstimatorSetup& setup);
  ~GraphSlam() override;

  std::string name() const override { return "graph"; }
  Status predict(const Control& u, double dt_s) override;
  Status update(const Scan& scan) override;
  Pose2 pose_mean() const override;
  Eigen::Matrix3d pose_covariance() const override;
  std::vector<LandmarkEstimate> landmarks() const override;
  int landmark_count() const override;
  std::vector<SightingAssociation> last_association() const override { return association_; }
  bool smooths() const override { return true; }
  std::optional<SmoothedEstimate> finish(Status* status) override;

  int pose_node_count() const;
  // The graph so far as g2o text (graph/graph_file.hpp, format_g2o: sightings as
  // EDGE_SE2_XY), its vertices at the current estimate.
  std::string g2o_text() const;
  int solve_count() const { return solves_; }

 private:
  struct State;
  Status solve(bool all_covariances, std::vector<std::pair<std::string, std::string>>* notes);

  EstimatorSetup setup_;
  std::unique_ptr<State> state_;
  std::vector<SightingAssociation> association_;
  int solves_ = 0;
};

}  // namespace slamlab
