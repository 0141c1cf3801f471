#include "core/estimator.hpp"

#include "core/dead_reckoning.hpp"
#include "core/ekf.hpp"
#include "core/fastslam.hpp"
#include "core/particle_filter.hpp"
#include "core/ukf.hpp"

namespace slamlab {

std::vector<std::string> estimator_names() { return {"ekf", "ukf", "pf", "fastslam1", "fastslam2", "dr"}; }

std::unique_ptr<Estimator> make_estimator(const std::string& name, const EstimatorSetup& setup) {
  if (name == "ekf") return std::make_unique<ExtendedKalmanFilter>(setup);
  if (name == "ukf") return std::make_unique<UnscentedKalmanFilter>(setup);
  if (name == "pf") return std::make_unique<ParticleFilter>(setup);
  if (name == "fastslam1") return std::make_unique<FastSlam>(setup, FastSlam::Version::k1);
  if (name == "fastslam2") return std::make_unique<FastSlam>(setup, FastSlam::Version::k2);
  if (name == "dr") return std::make_unique<DeadReckoning>(setup);
  return nullptr;
}

}  // namespace slamlab
