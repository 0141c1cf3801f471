#include "sim/run_filters.hpp"

#include <chrono>
#include <stdexcept>

namespace slamlab {

EstimatorSetup estimator_setup(const SimulationOptions& sim, Problem problem,
                               const UnscentedParams& unscented) {
  EstimatorSetup setup;
  setup.problem = problem;
  setup.initial_pose = sim.robot.initial_pose;
  setup.initial_cov = sim.robot.initial_cov;
  setup.noise.control_cov = sim.robot.control_noise_cov;
  setup.noise.process_cov = sim.robot.process_noise_cov;
  setup.noise.sensor_cov = sim.sensor.noise_cov;
  if (problem == Problem::kLocalization) setup.known_map = sim.landmarks;
  setup.unscented = unscented;
  return setup;
}

namespace {

// Feeds the steps to one estimator, filling its track.
void run_one(Estimator* estimator, const SimulatedRun& run, const FilterRunOptions& options,
             FilterTrack* track) {
  using Clock = std::chrono::steady_clock;
  const int steps = static_cast<int>(run.steps.size());
  track->mean.reserve(static_cast<std::size_t>(steps));
  track->pose_cov.reserve(static_cast<std::size_t>(steps));
  const bool slam = options.problem == Problem::kSlam;
  const int every = std::max(1, options.snapshot_every);
  Clock::duration busy{};
  int mapped = 0;

  for (int k = 0; k < steps; ++k) {
    const SimStep& step = run.steps[static_cast<std::size_t>(k)];
    const auto start = Clock::now();
    Status status = Status::ok();
    if (k > 0) status = estimator->predict(step.command, step.t_s - run.steps[k - 1].t_s);
    if (status) status = estimator->update(step.scan);
    busy += Clock::now() - start;
    if (!status) {
      track->status = "diverged";
      track->reason = status.reason();
      track->diverged_step = k;
      break;
    }
    track->mean.push_back(estimator->pose_mean());
    track->pose_cov.push_back(estimator->pose_covariance());
    if (!slam) continue;
    const int count = estimator->landmark_count();
    const bool last = k + 1 == steps;
    if (count > mapped || k % every == 0 || last) {
      std::vector<LandmarkEstimate> map = estimator->landmarks();
      for (int i = mapped; i < count; ++i) track->first_seen_step.push_back(k);
      mapped = count;
      if (k % every == 0 || last) track->snapshots.push_back(LandmarkSnapshot{k, std::move(map)});
    }
  }
  // A diverged filter's map is kept as it was before the failure.
  if (slam && track->status != "ok" && !track->mean.empty()) {
    const int last_good = static_cast<int>(track->mean.size()) - 1;
    if (track->snapshots.empty() || track->snapshots.back().step != last_good) {
      track->snapshots.push_back(LandmarkSnapshot{last_good, estimator->landmarks()});
      track->first_seen_step.resize(track->snapshots.back().landmarks.size(), last_good);
    }
  }
  const double ran = std::max<std::size_t>(1, track->mean.size());
  track->runtime_us_per_step =
      std::chrono::duration<double, std::micro>(busy).count() / ran;
}

}  // namespace

RunRecord run_filters(const SimulationOptions& sim, const SimulatedRun& run,
                      const FilterRunOptions& options) {
  RunRecord record;
  record.mode = options.problem == Problem::kSlam ? "slam" : "localization";
  record.seed = sim.seed;
  record.dt_s = sim.dt_s;
  record.sensor_max_range_m = sim.sensor.max_range_m;
  record.true_landmarks = sim.landmarks;
  record.waypoints_m = sim.path.waypoints_m;
  record.has_truth = true;
  record.snapshot_every = std::max(1, options.snapshot_every);
  for (const SimStep& s : run.steps) {
    record.t_s.push_back(s.t_s);
    record.true_pose.push_back(s.true_pose);
    record.command.push_back(s.command);
    record.scan.push_back(s.scan);
  }

  const EstimatorSetup setup = estimator_setup(sim, options.problem, options.unscented);
  const int total = static_cast<int>(options.filters.size());
  for (int f = 0; f < total; ++f) {
    const std::string& name = options.filters[static_cast<std::size_t>(f)];
    std::unique_ptr<Estimator> estimator = make_estimator(name, setup);
    if (!estimator) throw std::invalid_argument("unknown filter '" + name + "'");
    FilterTrack track;
    track.name = name;
    run_one(estimator.get(), run, options, &track);
    record.filters.push_back(std::move(track));
    if (options.progress) options.progress(f + 1, total);
  }
  return record;
}

}  // namespace slamlab
