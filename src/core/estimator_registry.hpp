#pragma once

// The one table of estimators. Scenario loader, command line, bench, report and picture
// style read it; adding an estimator is its own file pair plus one entry in
// estimator_registry.cpp.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/estimator.hpp"

namespace slamlab {

// The settings families of EstimatorSetup; an estimator reads only the ones its entry lists,
// and only those are checked (is_valid) when it is made.
enum class EstimatorSetting {
  kUnscented,
  kParticles,
  kAssociation,
  kInnovationGate,
  kProvisional,
  kGraph
};

struct EstimatorInfo {
  std::string name;               // as the scenario, the command line and the outputs spell it
  std::vector<Problem> problems;  // the problems it solves
  bool sample_based = false;      // particles: its covariance is a sample statistic
  // One joint Gaussian over pose and map (a GaussianFilter): what the SLAM step bench times.
  bool joint_gaussian = false;
  std::string description;  // one line, for --help
  // A fixed display colour 0xRRGGBB, the same whatever the list; none: the pictures give
  // the next free colour by position.
  std::optional<std::uint32_t> colour_rgb;
  std::vector<EstimatorSetting> settings;
  std::function<std::unique_ptr<Estimator>(const EstimatorSetup&)> make;

  bool solves(Problem problem) const;
  bool reads(EstimatorSetting setting) const;
};

// Every estimator, in the order --help lists them.
const std::vector<EstimatorInfo>& estimator_registry();
// nullptr for an unknown name.
const EstimatorInfo* find_estimator(const std::string& name);

std::vector<std::string> estimator_names_for(Problem problem);
// False for an unknown name.
bool estimator_solves(const std::string& name, Problem problem);
bool estimator_is_sample_based(const std::string& name);

// "slam" or "localization", as the scenario's mode and the messages spell them.
const char* problem_name(Problem problem);
// The problem problem_name spells `name`; nullopt for any other text.
std::optional<Problem> problem_from_name(const std::string& name);

// Whether the settings the named estimator reads are valid (is_valid of each); why says which
// is not.
bool estimator_settings_valid(const EstimatorInfo& info, const EstimatorSetup& setup,
                              std::string* why);

// The seed of the named estimator's own random numbers: SplitMix64 of the run seed and a
// hash of the name, so every estimator has its own reproducible stream, the same whichever
// others run beside it and in whatever order.
std::uint64_t estimator_random_seed(std::uint64_t run_seed, const std::string& name);

// The association method named for estimator in by_name, else fallback.
AssociationMethod association_method_for(
    const std::vector<std::pair<std::string, AssociationMethod>>& by_name,
    const std::string& estimator, AssociationMethod fallback);

// The estimator settings a run is given beyond its noise model (scenario keys
// sensor.association*, sensor.prune_landmarks, sensor.confirm_*, particles.*), read by the scenario
// loader straight into core's settings structs.
struct EstimatorOptions {
  AssociationParams association;  // method, gates; the method of every estimator not named below
  // Per-estimator methods (the scenario's sensor.association given as an object).
  std::vector<std::pair<std::string, AssociationMethod>> association_by_filter;
  ParticleParams particles;
  ProvisionalParams provisional;  // sensor.confirm_sightings, sensor.confirm_window_s
  GraphParams graph;              // the scenario's graph section

  AssociationMethod method_for(const std::string& estimator) const {
    return association_method_for(association_by_filter, estimator, association.method);
  }
};

// The setup of one estimator of a run: base with its association method and its own seed.
EstimatorSetup setup_for_estimator(const std::string& name, EstimatorSetup base,
                                   AssociationMethod method, std::uint64_t run_seed);
// The same with the method options give it (options.method_for(name)).
EstimatorSetup setup_for_estimator(const std::string& name, const EstimatorSetup& base,
                                   const EstimatorOptions& options, std::uint64_t run_seed);

}  // namespace slamlab
