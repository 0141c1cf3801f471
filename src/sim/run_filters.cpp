#include "sim/run_filters.hpp"

namespace slamlab {

RunInputs simulated_inputs(const SimulationOptions& sim, const SimulatedRun& run, Problem problem,
                           const UnscentedParams& unscented) {
  RunInputs in;
  RunRecord& record = in.record;
  record.seed = sim.seed;
  record.dt_s = sim.dt_s;
  record.sensor_max_range_m = sim.sensor.max_range_m;
  record.true_landmarks = sim.landmarks;
  record.waypoints_m = sim.path.waypoints_m;
  record.has_truth = true;
  for (const SimStep& s : run.steps) {
    record.t_s.push_back(s.t_s);
    record.true_pose.push_back(s.true_pose);
    record.command.push_back(s.command);
    record.scan.push_back(s.scan);
    record.scan_truth.push_back(s.truth);
  }

  EstimatorSetup& setup = in.setup;
  setup.problem = problem;
  setup.initial_pose = sim.robot.initial_pose;
  setup.initial_cov = sim.robot.initial_cov;
  setup.motion = sim.robot.motion;
  setup.noise.control_cov = sim.robot.control_noise_cov;
  setup.noise.process_cov = sim.robot.process_noise_cov;
  setup.noise.sensor_cov = sim.sensor.noise_cov;
  if (problem == Problem::kLocalization) setup.known_map = sim.landmarks;
  setup.unscented = unscented;
  setup.association = sim.estimators.association;
  setup.particles = sim.estimators.particles;
  setup.provisional = sim.estimators.provisional;
  setup.graph = sim.estimators.graph;
  in.association_by_estimator = sim.estimators.association_by_filter;
  return in;
}

EstimatorSetup estimator_setup(const SimulationOptions& sim, Problem problem,
                               const UnscentedParams& unscented) {
  RunInputs in = simulated_inputs(sim, SimulatedRun{}, problem, unscented);
  in.association_by_estimator.clear();
  return estimator_setup_for("ekf", in);
}

RunRecord run_filters(const SimulationOptions& sim, const SimulatedRun& run,
                      const FilterRunOptions& options) {
  RunLoopOptions loop;
  loop.estimators = options.filters;
  loop.snapshot_every = options.snapshot_every;
  loop.progress = options.progress;
  return run_estimators(simulated_inputs(sim, run, options.problem, options.unscented), loop);
}

}  // namespace slamlab
