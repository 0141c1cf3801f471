#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "core/estimator_registry.hpp"
#include "sim/slam_workload.hpp"

namespace slamlab {
namespace {

// The value below which a fraction q of the sorted values lie (nearest rank, rounded down).
double quantile_of_sorted(const std::vector<double>& sorted, double q) {
  return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
}

// One read-and-write pass over a covariance matrix of the filter's size, in microseconds
// (median of 15): the yardstick the step times are divided by, measured in the same process.
double covariance_pass_us(int state_dim) {
  Eigen::MatrixXd p = Eigen::MatrixXd::Identity(state_dim, state_dim);
  volatile double factor_volatile = 1.0;
  const double factor = factor_volatile;
  std::vector<double> times_us;
  for (int r = 0; r < 15; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    p *= factor;
    const auto t1 = std::chrono::steady_clock::now();
    times_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  volatile double sink = p(state_dim - 1, state_dim - 1);
  (void)sink;
  std::sort(times_us.begin(), times_us.end());
  return times_us[times_us.size() / 2];
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int bench_command(const BenchArgs& args) {
  const EstimatorInfo* info = find_estimator(args.filter);
  if (!info || !info->joint_gaussian) {
    throw UsageError("bench: --filter: expected " + workload_estimator_names() + ", found '" +
                     args.filter + "'");
  }
  SlamWorkload workload(args.landmarks, args.visible);
  std::unique_ptr<GaussianFilter> filter = workload.make_mapped_filter(args.filter);
  if (args.dense) filter->set_compression({1 << 30, 1.5, 40, 100});
  const int global_before = filter->state().global_update_count();
  const int steps = args.steps > 0          ? args.steps
                    : args.landmarks <= 100 ? 2000
                    : args.landmarks <= 500 ? 1000
                                            : 500;

  using Clock = std::chrono::steady_clock;
  std::vector<double> predict_us, update_us, step_us;
  for (int s = 0; s < steps; ++s) {
    const SlamWorkload::Step step = workload.next_step();
    const auto t0 = Clock::now();
    Status st = filter->predict(step.command, workload.dt_s());
    const auto t1 = Clock::now();
    if (st) st = filter->update(step.scan);
    const auto t2 = Clock::now();
    if (!st) throw std::runtime_error("bench: filter failed: " + st.reason());
    predict_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    update_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
    step_us.push_back(std::chrono::duration<double, std::micro>(t2 - t0).count());
  }
  nlohmann::ordered_json j;
  j["filter"] = args.filter;
  j["landmarks"] = args.landmarks;
  j["visible"] = args.visible;
  j["state_dim"] = 3 + 2 * args.landmarks;
  j["steps"] = steps;
  j["us_per_step"] = median(step_us);
  j["us_per_predict"] = median(predict_us);
  j["us_per_update"] = median(update_us);
  double sum_us = 0.0;
  for (double t : step_us) sum_us += t;
  j["us_per_step_mean"] = sum_us / static_cast<double>(step_us.size());
  std::sort(step_us.begin(), step_us.end());
  j["us_per_step_p90"] = quantile_of_sorted(step_us, 0.9);
  j["us_per_step_p99"] = quantile_of_sorted(step_us, 0.99);
  j["us_per_step_max"] = step_us.back();
  // The same in passes over the covariance, which a loaded machine inflates less than
  // microseconds.
  const double pass_us = covariance_pass_us(3 + 2 * args.landmarks);
  j["us_per_covariance_pass"] = pass_us;
  j["passes_per_step_mean"] = j["us_per_step_mean"].get<double>() / pass_us;
  j["passes_per_step_p99"] = quantile_of_sorted(step_us, 0.99) / pass_us;
  j["passes_per_step_max"] = step_us.back() / pass_us;
  // The compressed filter's global updates (the slow steps), and whether it ran at all.
  j["compressed"] = !args.dense && filter->state().compression().min_dim <= 3 + 2 * args.landmarks;
  j["global_updates"] = filter->state().global_update_count() - global_before;
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

}  // namespace slamlab
