#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/gaussian_filter.hpp"
#include "core/random.hpp"

namespace slamlab {

// A synthetic SLAM workload for timing: N landmarks on a grid 1 m apart, all mapped from the
// start, and a robot driving a slow circle (radius 2 m) that sees the K landmarks nearest to
// it at every step.
// Shared by `slamlab bench` and the Google Benchmark programs, so both time the same thing.
class SlamWorkload {
 public:
  struct Step {
    Control command;
    Observations scan;
  };

  SlamWorkload(int landmarks, int visible, std::uint64_t seed = 7);

  // A filter ("ekf" or "ukf") with every landmark already in its map.
  std::unique_ptr<GaussianFilter> make_mapped_filter(const std::string& name) const;
  // The next period's command and its K sightings (true pose advanced without noise).
  Step next_step();
  double dt_s() const { return 0.1; }
  const EstimatorSetup& setup() const { return setup_; }

 private:
  Observations sight(const std::vector<int>& ids);

  std::vector<Landmark> landmarks_;
  int visible_;
  EstimatorSetup setup_;
  Pose2 pose_ = Pose2::Zero();
  RandomStream noise_;
};

}  // namespace slamlab
