#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/gaussian_filter.hpp"
#include "core/random.hpp"

namespace slamlab {

// The estimators the workload can time, from the registry's joint_gaussian entries:
// "ekf or ukf".
std::string workload_estimator_names();

// A synthetic SLAM workload for timing: N landmarks on a grid 1 m apart, all mapped from the
// start, and a robot driving a slow circle (radius 2 m) that sees the K landmarks nearest to
// it at every step.
// Shared by `slamlab bench` and the Google Benchmark programs, so both time the same thing.
class SlamWorkload {
 public:
  struct Step {
    Control command;
    Scan scan;
  };

  SlamWorkload(int landmarks, int visible, std::uint64_t seed = 7);

  // An estimator of workload_estimator_names() with every landmark already in its map;
  // throws std::invalid_argument for any other name.
  std::unique_ptr<GaussianFilter> make_mapped_filter(const std::string& name) const;
  // The next period's command and its K sightings (true pose advanced without noise).
  Step next_step();
  double dt_s() const { return 0.1; }
  const EstimatorSetup& setup() const { return setup_; }

 private:
  Scan sight(const std::vector<int>& ids);

  std::vector<Landmark> landmarks_;
  int visible_;
  EstimatorSetup setup_;
  Pose2 pose_ = Pose2::Zero();
  RandomStream noise_;
};

}  // namespace slamlab
