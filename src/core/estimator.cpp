#include "core/estimator.hpp"

#include "core/dead_reckoning.hpp"
#include "core/ekf.hpp"
#include "core/ukf.hpp"

namespace slamlab {

std::vector<std::string> estimator_names() { return {"ekf", "ukf", "dr"}; }

std::unique_ptr<Estimator> make_estimator(const std::string& name, const EstimatorSetup& setup) {
  if (name == "ekf") return std::make_unique<ExtendedKalmanFilter>(setup);
  if (name == "ukf") return std::make_unique<UnscentedKalmanFilter>(setup);
  if (name == "dr") return std::make_unique<DeadReckoning>(setup);
  return nullptr;
}

}  // namespace slamlab
