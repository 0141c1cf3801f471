#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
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

// CPU time of all the process's threads, in microseconds: on a machine shared with other
// jobs, a step's wall time includes the time it waited for a core, its CPU time does not.
double process_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
}

struct PassTime {
  double wall_us = 0.0;
  double cpu_us = 0.0;
};

// One read-and-write pass over a covariance matrix of the filter's size, in microseconds of
// wall and of CPU time (medians of 15): the yardstick the step times are divided by,
// measured in the same process.
PassTime covariance_pass_us(int state_dim) {
  Eigen::MatrixXd p = Eigen::MatrixXd::Identity(state_dim, state_dim);
  volatile double factor_volatile = 1.0;
  const double factor = factor_volatile;
  std::vector<double> wall_us, cpu_us;
  for (int r = 0; r < 15; ++r) {
    const double c0 = process_cpu_us();
    const auto t0 = std::chrono::steady_clock::now();
    p *= factor;
    const auto t1 = std::chrono::steady_clock::now();
    cpu_us.push_back(process_cpu_us() - c0);
    wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  volatile double sink = p(state_dim - 1, state_dim - 1);
  (void)sink;
  std::sort(wall_us.begin(), wall_us.end());
  std::sort(cpu_us.begin(), cpu_us.end());
  return {wall_us[wall_us.size() / 2], cpu_us[cpu_us.size() / 2]};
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
  std::vector<double> predict_us, update_us, step_us, step_cpu_us;
  for (int s = 0; s < steps; ++s) {
    const SlamWorkload::Step step = workload.next_step();
    const double c0 = process_cpu_us();
    const auto t0 = Clock::now();
    Status st = filter->predict(step.command, workload.dt_s());
    const auto t1 = Clock::now();
    if (st) st = filter->update(step.scan);
    const auto t2 = Clock::now();
    step_cpu_us.push_back(process_cpu_us() - c0);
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
  // Which steps were slowest (0 = the first), to tell a stall from a wait for a core.
  j["slowest_step"] = std::max_element(step_us.begin(), step_us.end()) - step_us.begin();
  j["cpu_slowest_step"] =
      std::max_element(step_cpu_us.begin(), step_cpu_us.end()) - step_cpu_us.begin();
  std::sort(step_us.begin(), step_us.end());
  j["us_per_step_p90"] = quantile_of_sorted(step_us, 0.9);
  j["us_per_step_p99"] = quantile_of_sorted(step_us, 0.99);
  j["us_per_step_max"] = step_us.back();
  // The same in passes over the covariance, which a loaded machine inflates less than
  // microseconds.
  const PassTime pass = covariance_pass_us(3 + 2 * args.landmarks);
  const double pass_us = pass.wall_us;
  j["us_per_covariance_pass"] = pass_us;
  j["passes_per_step_mean"] = j["us_per_step_mean"].get<double>() / pass_us;
  j["passes_per_step_p99"] = quantile_of_sorted(step_us, 0.99) / pass_us;
  j["passes_per_step_max"] = step_us.back() / pass_us;
  // And by CPU time (all threads), step and pass alike: what a loaded machine's waits for a
  // core do not inflate.
  double cpu_sum_us = 0.0;
  for (double t : step_cpu_us) cpu_sum_us += t;
  std::sort(step_cpu_us.begin(), step_cpu_us.end());
  const double cpu_mean_us = cpu_sum_us / static_cast<double>(step_cpu_us.size());
  j["cpu_us_per_step"] = median(step_cpu_us);
  j["cpu_us_per_step_mean"] = cpu_mean_us;
  j["cpu_us_per_step_p99"] = quantile_of_sorted(step_cpu_us, 0.99);
  j["cpu_us_per_step_max"] = step_cpu_us.back();
  const double pass_cpu_us = std::max(pass.cpu_us, 1e-3);  // never a division by zero
  j["cpu_us_per_covariance_pass"] = pass_cpu_us;
  j["cpu_passes_per_step_mean"] = cpu_mean_us / pass_cpu_us;
  j["cpu_passes_per_step_p99"] = quantile_of_sorted(step_cpu_us, 0.99) / pass_cpu_us;
  j["cpu_passes_per_step_max"] = step_cpu_us.back() / pass_cpu_us;
  // The compressed filter's global updates (the slow steps), and whether it ran at all.
  j["compressed"] = !args.dense && filter->state().compression().min_dim <= 3 + 2 * args.landmarks;
  j["global_updates"] = filter->state().global_update_count() - global_before;
  j["active_dim_at_end"] = filter->state().active_dim();  // 0: dense
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

}  // namespace slamlab
