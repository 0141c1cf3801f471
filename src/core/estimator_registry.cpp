#include "core/estimator_registry.hpp"

#include <algorithm>

#include "core/dead_reckoning.hpp"
#include "core/ekf.hpp"
#include "core/fastslam.hpp"
#include "core/graph_slam.hpp"
#include "core/particle_filter.hpp"
#include "core/random.hpp"
#include "core/ukf.hpp"

namespace slamlab {
namespace {

using S = EstimatorSetting;
constexpr Problem kLoc = Problem::kLocalization;
constexpr Problem kSlam = Problem::kSlam;

template <typename T>
std::unique_ptr<Estimator> make(const EstimatorSetup& setup) {
  return std::make_unique<T>(setup);
}

std::vector<EstimatorInfo> build_registry() {
  // Colours: Okabe-Ito (safe for colour-blind readers).
  return {
      {"ekf",
       {kLoc, kSlam},
       false,
       true,
       "extended Kalman filter",
       0x0072B2u,
       {S::kAssociation, S::kInnovationGate, S::kProvisional},
       make<ExtendedKalmanFilter>},
      {"ukf",
       {kLoc, kSlam},
       false,
       true,
       "unscented Kalman filter (scaled unscented transform)",
       0xD55E00u,
       {S::kUnscented, S::kAssociation, S::kInnovationGate, S::kProvisional},
       make<UnscentedKalmanFilter>},
      // Monte Carlo localization needs the known map.
      {"pf",
       {kLoc},
       true,
       false,
       "particle filter (Monte Carlo localization)",
       std::nullopt,
       {S::kParticles, S::kAssociation},
       make<ParticleFilter>},
      {"fastslam1",
       {kSlam},
       true,
       false,
       "FastSLAM 1.0 (particles, one EKF per landmark)",
       std::nullopt,
       {S::kParticles, S::kAssociation, S::kProvisional},
       [](const EstimatorSetup& s) {
         return std::make_unique<FastSlam>(s, FastSlam::Version::k1);
       }},
      {"fastslam2",
       {kSlam},
       true,
       false,
       "FastSLAM 2.0 (particles drawn with the sightings, one EKF per landmark)",
       std::nullopt,
       {S::kParticles, S::kAssociation, S::kProvisional},
       [](const EstimatorSetup& s) {
         return std::make_unique<FastSlam>(s, FastSlam::Version::k2);
       }},
      {"graph",
       {kSlam},
       false,
       false,
       "smoother: full SLAM by nonlinear least squares over every scan's pose (Ceres)",
       0xE69F00u,
       {S::kGraph},
       make<GraphSlam>},
      {"dr",
       {kLoc, kSlam},
       false,
       false,
       "dead reckoning (controls only, for comparison)",
       std::nullopt,
       {},
       make<DeadReckoning>},
  };
}

}  // namespace

bool EstimatorInfo::solves(Problem problem) const {
  return std::find(problems.begin(), problems.end(), problem) != problems.end();
}

bool EstimatorInfo::reads(EstimatorSetting setting) const {
  return std::find(settings.begin(), settings.end(), setting) != settings.end();
}

const std::vector<EstimatorInfo>& estimator_registry() {
  static const std::vector<EstimatorInfo> registry = build_registry();
  return registry;
}

const EstimatorInfo* find_estimator(const std::string& name) {
  for (const EstimatorInfo& info : estimator_registry()) {
    if (info.name == name) return &info;
  }
  return nullptr;
}

std::vector<std::string> estimator_names() {
  std::vector<std::string> names;
  for (const EstimatorInfo& info : estimator_registry()) names.push_back(info.name);
  return names;
}

std::vector<std::string> estimator_names_for(Problem problem) {
  std::vector<std::string> names;
  for (const EstimatorInfo& info : estimator_registry()) {
    if (info.solves(problem)) names.push_back(info.name);
  }
  return names;
}

bool estimator_solves(const std::string& name, Problem problem) {
  const EstimatorInfo* info = find_estimator(name);
  return info && info->solves(problem);
}

bool estimator_is_sample_based(const std::string& name) {
  const EstimatorInfo* info = find_estimator(name);
  return info && info->sample_based;
}

const char* problem_name(Problem problem) {
  return problem == Problem::kSlam ? "slam" : "localization";
}

std::optional<Problem> problem_from_name(const std::string& name) {
  if (name == problem_name(Problem::kSlam)) return Problem::kSlam;
  if (name == problem_name(Problem::kLocalization)) return Problem::kLocalization;
  return std::nullopt;
}

bool estimator_settings_valid(const EstimatorInfo& info, const EstimatorSetup& setup,
                              std::string* why) {
  if (!setup.motion) {
    if (why) *why = "no motion model";
    return false;
  }
  if (info.reads(S::kUnscented) && !setup.unscented.is_valid(why)) return false;
  if (info.reads(S::kParticles) && !setup.particles.is_valid(why)) return false;
  if (info.reads(S::kAssociation) && !setup.association.is_valid(why)) return false;
  if (info.reads(S::kInnovationGate) && !setup.innovation_gate.is_valid(why)) return false;
  if (info.reads(S::kProvisional) && !setup.provisional.is_valid(why)) return false;
  if (info.reads(S::kGraph) && !graph_setup_valid(setup, why)) return false;
  return true;
}

std::unique_ptr<Estimator> make_estimator(const std::string& name, const EstimatorSetup& setup,
                                          std::string* why) {
  const EstimatorInfo* info = find_estimator(name);
  std::string reason;
  if (!info) {
    if (why) *why = "make_estimator: unknown estimator '" + name + "'";
    return nullptr;
  }
  if (!info->solves(setup.problem)) {
    if (why) *why = "make_estimator: '" + name + "' does not solve " + problem_name(setup.problem);
    return nullptr;
  }
  if (!estimator_settings_valid(*info, setup, &reason)) {
    if (why) *why = "make_estimator: '" + name + "': " + reason;
    return nullptr;
  }
  return info->make(setup);
}

std::uint64_t estimator_random_seed(std::uint64_t run_seed, const std::string& name) {
  // FNV-1a of the name, then mixed twice, so that neighbouring run seeds and similar names
  // give unrelated streams (and none equals the simulation's own streams).
  std::uint64_t name_hash = 0xcbf29ce484222325ULL;
  for (const char c : name) {
    name_hash = (name_hash ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  }
  return splitmix64(splitmix64(run_seed) ^ splitmix64(0x5EED0000ULL ^ name_hash));
}

AssociationMethod association_method_for(
    const std::vector<std::pair<std::string, AssociationMethod>>& by_name,
    const std::string& estimator, AssociationMethod fallback) {
  for (const auto& [name, method] : by_name) {
    if (name == estimator) return method;
  }
  return fallback;
}

EstimatorSetup setup_for_estimator(const std::string& name, EstimatorSetup base,
                                   AssociationMethod method, std::uint64_t run_seed) {
  base.association.method = method;
  base.random_seed = estimator_random_seed(run_seed, name);
  return base;
}

EstimatorSetup setup_for_estimator(const std::string& name, const EstimatorSetup& base,
                                   const EstimatorOptions& options, std::uint64_t run_seed) {
  return setup_for_estimator(name, base, options.method_for(name), run_seed);
}

}  // namespace slamlab
