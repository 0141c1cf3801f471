#include "scenario/scenario_sections.hpp"

#include <algorithm>

#include "core/estimator_registry.hpp"
#include "io/input_checks.hpp"

namespace slamlab::scenario_input {
namespace {

const std::vector<std::string> kUkfKeys = {"alpha", "beta", "kappa"};
const std::vector<std::string> kParticleKeys = {"count", "resample_threshold"};

}  // namespace

std::vector<std::string> read_filters(const JsonReader& reader, const json& list, Problem problem) {
  // The names a scenario may list are exactly the registry's, so a new estimator needs no
  // change here.
  const std::vector<std::string> known = estimator_names();
  const bool slam = problem == Problem::kSlam;
  const std::vector<std::string> for_mode = estimator_names_for(problem);
  const std::string names = quoted_list(known);
  if (!list.is_array() || list.empty()) {
    reader.fail("filters", "a non-empty list of filter names (" + names + ")", list);
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = index("filters", i);
    const std::string name = reader.string(list[i], path, "a filter name (" + names + ")");
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      reader.fail(path, names, list[i]);
    }
    if (!estimator_solves(name, problem)) {
      reader.fail_text(path,
                       std::string("a filter for mode \"") + (slam ? "slam" : "localization") +
                           "\" (" + quoted_list(for_mode) + ")",
                       describe(list[i]) + (slam ? ", which needs the known map of mode "
                                                   "\"localization\""
                                                 : ", which builds a map (mode \"slam\")"));
    }
    const auto previous = std::find(out.begin(), out.end(), name);
    if (previous != out.end()) {
      reader.fail_text(path, "each filter once",
                       dump(list[i]) + " again (already filters[" +
                           std::to_string(previous - out.begin()) + "])");
    }
    out.push_back(name);
  }
  return out;
}

void read_unscented(const JsonReader& reader, const json& ukf, UnscentedParams* out) {
  reader.check_object(ukf, "ukf", kUkfKeys, "an object with alpha, beta, kappa");
  if (const json* alpha = find(ukf, "alpha")) {
    out->alpha = reader.number(*alpha, "ukf.alpha", "a number > 0", positive);
  }
  if (const json* beta = find(ukf, "beta")) {
    out->beta = reader.number(*beta, "ukf.beta", "a number >= 0", non_negative);
  }
  if (const json* kappa = find(ukf, "kappa")) {
    // lambda + n = alpha^2 (n + kappa) must be positive for the smallest state, the pose
    // (n = 3); since alpha > 0 that is kappa > -3.
    out->kappa =
        reader.number(*kappa, "ukf.kappa", "a number > -3 (so that alpha^2 (3 + kappa) > 0)",
                      [](double k) { return 3.0 + k > 0.0; });
  }
}

void read_particles(const JsonReader& reader, const json& particles, ParticleParams* out) {
  std::string keys;  // "count and resample_threshold", so a new key needs no other edit here
  for (std::size_t i = 0; i < kParticleKeys.size(); ++i) {
    keys += (i == 0 ? "" : i + 1 == kParticleKeys.size() ? " and " : ", ") + kParticleKeys[i];
  }
  reader.check_object(particles, "particles", kParticleKeys, "an object with " + keys);
  if (const json* count = find(particles, "count")) {
    out->count =
        reader.integer(*count, "particles.count",
                       "an integer from 1 to " + std::to_string(input_checks::kMaxParticles), 1,
                       input_checks::kMaxParticles);
  }
  if (const json* threshold = find(particles, "resample_threshold")) {
    out->resample_threshold =
        reader.number(*threshold, "particles.resample_threshold", "a number from 0 to 1",
                      [](double x) { return x >= 0.0 && x <= 1.0; });
  }
}
}  // namespace slamlab::scenario_input
