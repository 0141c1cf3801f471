#include "sim/run_filters.hpp"

#include "core/estimator_registry.hpp"
#include "record/feed.hpp"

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
  setup.association = sim.estimators.association;
  // Landmarks predicted a little beyond the sensor's reach are still offered as candidates:
  // the predicted range is off by the pose error.
  if (setup.association.candidate_range_m <= 0.0) {
    setup.association.candidate_range_m = 1.5 * sim.sensor.max_range_m;
  }
  if (setup.association.sensor_range_m <= 0.0) {
    setup.association.sensor_range_m = sim.sensor.max_range_m;
  }
  setup.particles = sim.estimators.particles;
  setup.random_seed = filter_random_seed(sim.seed, "ekf");
  return setup;
}

std::uint64_t filter_random_seed(std::uint64_t scenario_seed, const std::string& filter_name) {
  return estimator_random_seed(scenario_seed, filter_name);
}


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
    record.scan_truth.push_back(s.truth);
  }

  const EstimatorSetup setup = estimator_setup(sim, options.problem, options.unscented);
  const int total = static_cast<int>(options.filters.size());
  for (int f = 0; f < total; ++f) {
    const std::string& name = options.filters[static_cast<std::size_t>(f)];
    EstimatorSetup own = setup;
    own.association.method = sim.estimators.method_for(name);
    own.random_seed = filter_random_seed(sim.seed, name);
    std::unique_ptr<Estimator> estimator = make_estimator(name, own);
    if (!estimator) throw std::invalid_argument("unknown filter '" + name + "'");
    FilterTrack track;
    track.name = name;
    track.association_method = association_method_name(own.association.method);
    feed_estimator(estimator.get(), record, options.problem == Problem::kSlam,
                   options.snapshot_every, &track);
    record.filters.push_back(std::move(track));
    if (options.progress) options.progress(f + 1, total);
  }
  return record;
}

}  // namespace slamlab
