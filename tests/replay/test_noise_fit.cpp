// The noise fit on synthetic recordings whose calibration and noise are known: every fitted
// value within three of its standard errors (the delays within one step of their grid), and
// the calibration it gives takes the systematic errors out of the events.
#include <gtest/gtest.h>

#include <cmath>
#include <unordered_map>

#include "core/angles.hpp"
#include "core/motion_model.hpp"
#include "core/random.hpp"
#include "core/range_bearing.hpp"
#include "replay/noise_fit.hpp"
#include "replay/replay.hpp"

namespace {

using namespace slamlab;

struct Truth {
  ReplayCalibration calibration;
  double range_std_m = 0.05;
  double bearing_std_rad = 0.01;
};

Truth known() {
  Truth t;
  t.calibration.command_delay_s = 0.2;
  t.calibration.v_scale = 0.9;
  t.calibration.omega_scale = 0.95;
  t.calibration.sighting_delay_s = 0.05;
  t.calibration.range_bias_m = 0.04;
  t.calibration.range_scale = 1.02;
  t.calibration.range_off_axis_per_rad2 = -0.45;
  t.calibration.bearing_bias_rad = -0.01;
  return t;
}

// A robot weaving among landmarks for `duration_s`: commands at 50 Hz, the true motion is
// the commands scaled and delayed, Vicon at 100 Hz, sightings at 5 Hz of every landmark in
// a 1 rad field of view, stamped late by the sighting delay.
ReplayInput synthetic(const Truth& truth, double duration_s, std::uint64_t seed) {
  RandomStream rng(seed, 0);
  const ReplayCalibration& c = truth.calibration;
  ReplayInput in;
  in.name = "synthetic";
  int id = 1;
  for (double x = -4.0; x <= 4.0; x += 2.0)
    for (double y = -4.0; y <= 4.0; y += 2.0) in.landmarks.push_back({id++, x, y, 0});
  const double command_dt = 0.02, truth_dt = 0.01;
  for (double t = 0.0; t < duration_s; t += command_dt) {
    const Control u{0.25 + 0.1 * std::sin(0.3 * t),
                    0.6 * std::sin(0.45 * t) + 0.2 * std::sin(1.7 * t)};
    in.controls.push_back({t, u});
  }
  auto command_at = [&](double t) {
    const double issued = t - c.command_delay_s;
    if (issued < 0.0) return Control{};
    const auto k = static_cast<std::size_t>(issued / command_dt);
    const Control u = in.controls[std::min(k, in.controls.size() - 1)].u;
    return Control{u.v_mps * c.v_scale, u.omega_radps * c.omega_scale};
  };
  Pose2 pose(0.0, -3.0, 0.0);
  for (double t = 0.0; t < duration_s; t += truth_dt) {
    in.truth.push_back({t, pose});
    pose = motion_step(pose, command_at(t), truth_dt);
  }
  for (double t = 0.5; t < duration_s - 0.5; t += 0.2) {
    const Pose2 p = *interpolate_truth(in.truth, t);
    for (const Landmark& l : in.landmarks) {
      const Eigen::Vector2d z = observe_landmark(p, Eigen::Vector2d(l.x_m, l.y_m));
      if (std::abs(z(1)) > 0.5 || z(0) > 5.0) continue;
      const double b = z(1);
      Sighting s;
      s.landmark_id = l.id;
      s.range_m = c.range_bias_m + z(0) * (c.range_scale + c.range_off_axis_per_rad2 * b * b) +
                  truth.range_std_m * rng.normal();
      s.bearing_rad = wrap_angle(b + c.bearing_bias_rad + truth.bearing_std_rad * rng.normal());
      in.sightings.push_back({t + c.sighting_delay_s, s, std::nullopt});
    }
  }
  return in;
}

void expect_within(const Estimate& e, double truth, double k, const char* what) {
  EXPECT_GT(e.se, 0.0) << what;
  EXPECT_LE(std::abs(e.value - truth), k * e.se)
      << what << ": " << e.value << " se " << e.se << ", true " << truth;
}

TEST(NoiseFit, RecoversKnownCalibrationAndNoiseWithinItsStandardErrors) {
  const Truth truth = known();
  const std::vector<ReplayInput> inputs{synthetic(truth, 300.0, 7), synthetic(truth, 300.0, 8)};
  const NoiseFit fit = fit_noise(inputs);
  const ReplayCalibration& c = truth.calibration;
  EXPECT_GT(fit.sightings, 1000);
  // The motion has no noise of its own: the delay's grid step is its resolution.
  expect_within(fit.command_delay_s, c.command_delay_s, 1.0, "command delay");
  expect_within(fit.sighting_delay_s, c.sighting_delay_s, 1.0, "sighting delay");
  EXPECT_NEAR(fit.v_scale.value, c.v_scale, 0.01);
  EXPECT_NEAR(fit.omega_scale.value, c.omega_scale, 0.01);
  expect_within(fit.range_bias_m, c.range_bias_m, 3.0, "range bias");
  expect_within(fit.range_scale, c.range_scale, 3.0, "range scale");
  expect_within(fit.range_off_axis_per_rad2, c.range_off_axis_per_rad2, 3.0, "off axis");
  expect_within(fit.bearing_bias_rad, c.bearing_bias_rad, 3.0, "bearing bias");
  // 1.4826 MAD is less efficient than the plain std (its se is about 1.65 times larger).
  expect_within(fit.range_std_m, truth.range_std_m, 3.0 * 1.65, "range std");
  expect_within(fit.bearing_std_rad, truth.bearing_std_rad, 3.0 * 1.65, "bearing std");
  // White sensor noise: successive sightings uncorrelated, nothing to inflate.
  EXPECT_LT(std::abs(fit.range_lag1_correlation), 0.1);
  EXPECT_LT(std::abs(fit.bearing_lag1_correlation), 0.1);
  // Commands that explain the motion exactly once calibrated: no odometry error left.
  ASSERT_FALSE(fit.odometry.empty());
  EXPECT_LT(fit.odometry.back().distance_error_std_m, 0.01);
  EXPECT_LT(fit.odometry.back().heading_error_std_rad, 0.01);
}

TEST(NoiseFit, CorrelatedSensorErrorsInflateTheFiltersStd) {
  // A bias that stays for a landmark's whole pass: successive sightings nearly equal.
  Truth truth = known();
  truth.range_std_m = 1e-4;
  std::vector<ReplayInput> inputs{synthetic(truth, 200.0, 3)};
  RandomStream rng(11, 0);
  std::vector<double> bias(100);
  for (double& b : bias) b = 0.1 * rng.normal();
  for (SightingEvent& e : inputs[0].sightings)
    e.z.range_m += bias[static_cast<std::size_t>(e.z.landmark_id)];
  const NoiseFit fit = fit_noise(inputs);
  EXPECT_GT(fit.range_lag1_correlation, 0.9);
  EXPECT_GT(fit.range_std_inflation(), 4.0);
  const MrclamNoiseDefaults n = noise_from_fit(fit, mrclam_noise_defaults());
  EXPECT_DOUBLE_EQ(n.range_std_m, fit.range_std_m.value * fit.range_std_inflation());
}

TEST(NoiseFit, CalibrationTakesTheSystematicErrorsOut) {
  const Truth truth = known();
  const ReplayInput in = synthetic(truth, 100.0, 5);
  const ReplayInput fixed = calibrated(in, truth.calibration);
  std::unordered_map<int, Eigen::Vector2d> map;
  for (const Landmark& l : in.landmarks) map[l.id] = Eigen::Vector2d(l.x_m, l.y_m);
  double sq = 0.0;
  for (const SightingEvent& e : fixed.sightings) {
    const Eigen::Vector2d z =
        observe_landmark(*interpolate_truth(fixed.truth, e.t_s), map.at(e.z.landmark_id));
    sq += (e.z.range_m - z(0)) * (e.z.range_m - z(0));
  }
  // Only the white noise is left (its std divided by the range scale, about 1).
  EXPECT_NEAR(std::sqrt(sq / static_cast<double>(fixed.sightings.size())), truth.range_std_m,
              0.005);
  EXPECT_DOUBLE_EQ(fixed.controls[10].t_s, in.controls[10].t_s + 0.2);
  EXPECT_DOUBLE_EQ(fixed.controls[10].u.v_mps, in.controls[10].u.v_mps * 0.9);
  EXPECT_TRUE(ReplayCalibration{}.is_identity());
  EXPECT_FALSE(truth.calibration.is_identity());
}

}  // namespace
