// Soak: one estimator over a long simulated run of a shipped scenario, checked at every step
// (pose mean finite; pose covariance finite, symmetric and positive definite, semi-definite
// at the start of a SLAM run, the map's anchor; SLAM: every
// landmark estimate too at each snapshot; no divergence), with the resident memory sampled
// as it goes and required flat once warmed up. The run is simulated and fed in chunks
// through the library's run loop (simulate, simulated_inputs, feed_estimator), each chunk
// starting where the last one ended with a seed of its own, so that the test itself holds
// one chunk at a time and any growth of memory is the estimator's.
//
// This executable runs 10^5 localization steps per estimator (ctest, CI; 2 x 10^4 under the
// sanitizers). Built with
// SLAMLAB_SOAK_LONG (the `soak` ctest label, configure with -DSLAMLAB_SOAK=ON), it runs
// 10^6 localization steps and 10^5 SLAM steps per estimator.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "core/estimator_registry.hpp"
#include "record/run_loop.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"
#include "support/sanitizers.hpp"

namespace slamlab {
namespace {

constexpr int kChunkSteps = 10'000;
// Memory may grow while caches and the allocator's pools fill (the warm-up below); after
// that it must stay within this much of what it was (the allocator's pages of one chunk's
// vectors move around a little).
constexpr double kWarmUpS = 60.0;
constexpr long kRssToleranceKiB = 2048;

struct SoakCase {
  std::string estimator;
  Problem problem;
  long steps;
};

void PrintTo(const SoakCase& c, std::ostream* out) {
  *out << c.estimator << " " << problem_name(c.problem) << " " << c.steps << " steps";
}

std::string case_name(const ::testing::TestParamInfo<SoakCase>& info) {
  return std::string(problem_name(info.param.problem)) + "_" + info.param.estimator + "_" +
         std::to_string(info.param.steps);
}

// Every estimator of the problem but a smoother (graph): it keeps and solves the whole
// history by design, so neither flat memory nor a track fed chunk by chunk applies to it
// (its final solve gives every step since the start); tests/smoother covers its runs.
std::vector<SoakCase> soak_cases(Problem problem, long steps) {
  std::vector<SoakCase> cases;
  for (const std::string& name : estimator_names_for(problem)) {
    EstimatorSetup setup;
    setup.problem = problem;
    std::string why;
    const std::unique_ptr<Estimator> estimator = make_estimator(name, setup, &why);
    if (estimator && estimator->smooths()) continue;
    cases.push_back({name, problem, steps});
  }
  return cases;
}

// VmRSS of this process from /proc/self/status, in KiB.
long resident_kib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) {
      std::istringstream fields(line.substr(6));
      long kib = 0;
      fields >> kib;
      return kib;
    }
  }
  return -1;
}

// Empty when P is finite, symmetric (to rounding) and positive definite (semi-definite when
// `semi`: the first step of a SLAM run, whose pose is the map's anchor with covariance 0);
// else what is wrong.
template <typename Matrix>
std::string covariance_problem(const Matrix& p, bool semi = false) {
  if (!p.allFinite()) return "not finite";
  const double scale = p.cwiseAbs().maxCoeff();
  if ((p - p.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return "not symmetric";
  if (semi) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(p, Eigen::EigenvaluesOnly);
    if (eigen.eigenvalues().minCoeff() < -1e-12 * scale) return "not positive semi-definite";
    return {};
  }
  Eigen::LLT<Eigen::MatrixXd> llt(p);
  if (llt.info() != Eigen::Success) return "not positive definite";
  return {};
}

std::string matrix_text(const Eigen::MatrixXd& m) {
  std::ostringstream out;
  out << m.format(Eigen::IOFormat(Eigen::FullPrecision, Eigen::DontAlignCols, " ", "; "));
  return out.str();
}

class Soak : public ::testing::TestWithParam<SoakCase> {};

TEST_P(Soak, EveryStepSoundAndMemoryFlat) {
  const SoakCase& c = GetParam();
  const bool slam = c.problem == Problem::kSlam;
  const std::string file = std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/" +
                           (slam ? "seed-slam.json" : "seed-localization.json");
  Scenario scenario = load_scenario(file);
  SimulationOptions sim = scenario.sim;
  sim.duration_s = kChunkSteps * sim.dt_s;
  sim.path.loops = 1'000'000;  // never done within a chunk

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  std::unique_ptr<Estimator> estimator;
  struct Sample {
    double elapsed_s;
    long step;
    long rss_kib;
  };
  std::vector<Sample> samples;
  long step = 0;
  for (int chunk = 0; step < c.steps; ++chunk) {
    const SimulatedRun run = simulate(sim);
    ASSERT_EQ(static_cast<long>(run.steps.size()), kChunkSteps + 1) << "chunk " << chunk;
    const RunInputs inputs = simulated_inputs(sim, run, c.problem, scenario.unscented);
    if (!estimator) {
      std::string why;
      estimator = make_estimator(c.estimator, estimator_setup_for(c.estimator, inputs), &why);
      ASSERT_TRUE(estimator) << why;
    }
    FilterTrack track;
    feed_estimator(estimator.get(), inputs.record, slam, kChunkSteps, &track);
    ASSERT_EQ(track.status, TrackStatus::kOk)
        << "diverged at step " << step + track.diverged_step << ": " << track.reason;
    ASSERT_EQ(track.mean.size(), run.steps.size());
    for (std::size_t k = 0; k < track.mean.size(); ++k) {
      ASSERT_TRUE(track.mean[k].allFinite()) << "step " << step + static_cast<long>(k);
      const bool anchor = slam && step == 0 && k == 0;
      const std::string problem = covariance_problem(track.pose_cov[k], anchor);
      ASSERT_TRUE(problem.empty()) << "step " << step + static_cast<long>(k) << ": pose covariance "
                                   << problem << ": " << matrix_text(track.pose_cov[k]);
    }
    for (const LandmarkSnapshot& snapshot : track.snapshots) {
      for (const LandmarkEstimate& e : snapshot.landmarks) {
        ASSERT_TRUE(e.mean_m.allFinite()) << "landmark " << e.id;
        const std::string problem = covariance_problem(e.cov_m2);
        ASSERT_TRUE(problem.empty()) << "step " << step + snapshot.step << ": landmark " << e.id
                                     << " covariance " << problem << ": " << matrix_text(e.cov_m2);
      }
    }
    step += kChunkSteps;
    samples.push_back(
        {std::chrono::duration<double>(Clock::now() - start).count(), step, resident_kib()});
    // The next chunk goes on from where this one ended.
    sim.robot.initial_pose = run.steps.back().true_pose;
    sim.seed += 1;
  }

  const double total_s = samples.back().elapsed_s;
  // The warm-up ends at the first sample past the first tenth of the steps and past the
  // first minute (a run shorter than two minutes: past the first tenth only).
  std::size_t warm = 0;
  while (warm + 1 < samples.size() &&
         (samples[warm].step < c.steps / 10 ||
          (samples[warm].elapsed_s < kWarmUpS && total_s >= 2 * kWarmUpS))) {
    ++warm;
  }
  long peak_after_warm_kib = samples[warm].rss_kib;
  for (std::size_t i = warm; i < samples.size(); ++i) {
    peak_after_warm_kib = std::max(peak_after_warm_kib, samples[i].rss_kib);
  }
  const long growth_kib = peak_after_warm_kib - samples[warm].rss_kib;
  std::printf(
      "soak %s %s: %ld steps in %.1f s (%.2f us/step); RSS %ld KiB after %ld steps (%.1f s), "
      "%ld KiB at most after, %ld KiB at the end\n",
      c.estimator.c_str(), problem_name(c.problem), step, total_s, 1e6 * total_s / step,
      samples[warm].rss_kib, samples[warm].step, samples[warm].elapsed_s, peak_after_warm_kib,
      samples.back().rss_kib);
#if defined(SLAMLAB_UNDER_ASAN)
  // AddressSanitizer keeps freed blocks in quarantine (up to 256 MB by default) instead of
  // reusing them, so resident memory grows whatever the code does: the memory figure is the
  // normal build's; this build checks every step's soundness above.
  static_cast<void>(growth_kib);
#else
  EXPECT_LE(growth_kib, kRssToleranceKiB) << "resident memory grew by " << growth_kib
                                          << " KiB after " << samples[warm].step << " steps";
#endif
}

#ifdef SLAMLAB_SOAK_LONG
INSTANTIATE_TEST_SUITE_P(Localization, Soak,
                         ::testing::ValuesIn(soak_cases(Problem::kLocalization, 1'000'000)),
                         case_name);
INSTANTIATE_TEST_SUITE_P(Slam, Soak, ::testing::ValuesIn(soak_cases(Problem::kSlam, 100'000)),
                         case_name);
#else
// Under the sanitizers (about 5x slower at -O1) a fifth of the steps, so the sanitizer build
// still watches the same loop for leaks and bad accesses over a long run.
#if defined(SLAMLAB_UNDER_ASAN)
constexpr long kCiLocalizationSteps = 20'000;
#else
constexpr long kCiLocalizationSteps = 100'000;
#endif
INSTANTIATE_TEST_SUITE_P(Localization, Soak,
                         ::testing::ValuesIn(soak_cases(Problem::kLocalization,
                                                        kCiLocalizationSteps)),
                         case_name);
#endif

}  // namespace
}  // namespace slamlab
