#include "sim/slam_workload.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "core/angles.hpp"
#include "core/estimator_registry.hpp"
#include "core/motion_model.hpp"
#include "core/range_bearing.hpp"

namespace slamlab {

std::string workload_estimator_names() {
  std::vector<std::string> names;
  for (const EstimatorInfo& info : estimator_registry()) {
    if (info.joint_gaussian) names.push_back(info.name);
  }
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    out += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  }
  return out;
}

SlamWorkload::SlamWorkload(int landmarks, int visible, std::uint64_t seed)
    : visible_(visible), noise_(seed, 99) {
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(landmarks))));
  for (int i = 0; i < landmarks; ++i) {
    // A grid 1 m apart centred on the origin, shifted so no landmark sits on the robot.
    landmarks_.push_back(
        Landmark{i + 1, (i % side - 0.5 * side) + 0.37, (i / side - 0.5 * side) + 0.41, 0});
  }
  setup_.problem = Problem::kSlam;
  setup_.initial_cov = Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal();
  setup_.noise.control_cov = Eigen::Vector2d(0.01 * 0.01, 0.02 * 0.02).asDiagonal();
  setup_.noise.process_cov = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  setup_.noise.sensor_cov = Eigen::Vector2d(0.02 * 0.02, 0.01 * 0.01).asDiagonal();
}

Scan SlamWorkload::sight(const std::vector<int>& indices) {
  Scan scan;
  for (int i : indices) {
    const Landmark& l = landmarks_[static_cast<std::size_t>(i)];
    const Eigen::Vector2d z = observe_landmark(pose_, Eigen::Vector2d(l.x_m, l.y_m));
    scan.push_back(Sighting{l.id, z(0) + 0.02 * noise_.normal(),
                            wrap_angle(z(1) + 0.01 * noise_.normal()), 0});
  }
  return scan;
}

std::unique_ptr<GaussianFilter> SlamWorkload::make_mapped_filter(const std::string& name) const {
  const EstimatorInfo* info = find_estimator(name);
  if (!info || !info->joint_gaussian) {
    throw std::invalid_argument("workload: expected " + workload_estimator_names() + ", found '" +
                                name + "'");
  }
  std::string why;
  std::unique_ptr<Estimator> made = make_estimator(name, setup_, &why);
  if (!made) throw std::invalid_argument("workload: " + why);
  std::unique_ptr<GaussianFilter> filter(dynamic_cast<GaussianFilter*>(made.get()));
  if (!filter) throw std::logic_error("workload: '" + name + "' is not a GaussianFilter");
  (void)made.release();
  filter->reserve_landmarks(static_cast<int>(landmarks_.size()));
  // Map everything from the start pose: one scan that sees the whole map.
  SlamWorkload copy = *this;
  std::vector<int> all(landmarks_.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  if (Status s = filter->update(copy.sight(all)); !s) {
    throw std::runtime_error("workload: mapping failed: " + s.reason());
  }
  return filter;
}

SlamWorkload::Step SlamWorkload::next_step() {
  Step step;
  step.command = Control{0.2, 0.1};
  pose_ = motion_step(pose_, step.command, dt_s());
  // The K landmarks nearest the robot, as a range-limited sensor in a mapped area sees
  // them: the set changes slowly as the robot drives, as it does on a real floor.
  std::vector<std::pair<double, int>> by_distance;
  by_distance.reserve(landmarks_.size());
  for (std::size_t i = 0; i < landmarks_.size(); ++i) {
    const Landmark& l = landmarks_[i];
    by_distance.emplace_back(std::hypot(l.x_m - pose_(0), l.y_m - pose_(1)), static_cast<int>(i));
  }
  const auto k = std::min<std::size_t>(static_cast<std::size_t>(visible_), by_distance.size());
  std::partial_sort(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(k),
                    by_distance.end());
  std::vector<int> ids;
  for (std::size_t i = 0; i < k; ++i) ids.push_back(by_distance[i].second);
  std::sort(ids.begin(), ids.end());
  step.scan = sight(ids);
  return step;
}

}  // namespace slamlab
