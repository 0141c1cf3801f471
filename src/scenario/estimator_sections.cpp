#include "scenario/scenario_sections.hpp"

#include <algorithm>
#include <limits>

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

namespace {

// A number of an estimator's section: any finite number here; its range is the settings' own
// rule (first_invalid), which the log reader applies too.
double setting_number(const JsonReader& reader, const json& value, const std::string& path) {
  return reader.number(value, path, "a number", [](double) { return true; });
}

// Refuses the first setting of `section` (ukf, particles) that its rule refuses, naming
// section.KEY and the value given.
template <typename Params>
void check_settings(const JsonReader& reader, const json& section, const std::string& name,
                    const Params& params) {
  if (const auto invalid = params.first_invalid()) {
    const std::string path = name + "." + invalid->key;
    const json* given = find(section, invalid->key);
    if (given) reader.fail(path, invalid->expected, *given);
    reader.fail_text(path, invalid->expected, "the default");
  }
}

}  // namespace

void read_unscented(const JsonReader& reader, const json& ukf, UnscentedParams* out) {
  reader.check_object(ukf, "ukf", kUkfKeys, "an object with alpha, beta, kappa");
  if (const json* alpha = find(ukf, "alpha"))
    out->alpha = setting_number(reader, *alpha, "ukf.alpha");
  if (const json* beta = find(ukf, "beta")) out->beta = setting_number(reader, *beta, "ukf.beta");
  if (const json* kappa = find(ukf, "kappa"))
    out->kappa = setting_number(reader, *kappa, "ukf.kappa");
  check_settings(reader, ukf, "ukf", *out);
}

void read_particles(const JsonReader& reader, const json& particles, ParticleParams* out) {
  std::string keys;  // "count and resample_threshold", so a new key needs no other edit here
  for (std::size_t i = 0; i < kParticleKeys.size(); ++i) {
    keys += (i == 0 ? "" : i + 1 == kParticleKeys.size() ? " and " : ", ") + kParticleKeys[i];
  }
  reader.check_object(particles, "particles", kParticleKeys, "an object with " + keys);
  if (const json* count = find(particles, "count")) {
    // The upper bound is the input limit both readers check; the rest is the settings' rule.
    out->count =
        reader.integer(*count, "particles.count",
                       "an integer from 1 to " + std::to_string(input_checks::kMaxParticles),
                       std::numeric_limits<int>::min(), input_checks::kMaxParticles);
  }
  if (const json* threshold = find(particles, "resample_threshold")) {
    out->resample_threshold = setting_number(reader, *threshold, "particles.resample_threshold");
  }
  check_settings(reader, particles, "particles", *out);
}

void read_graph(const JsonReader& reader, const json& graph, GraphParams* out) {
  static const std::vector<std::string> keys = {"resolve_every", "robust", "robust_scale",
                                                "max_iterations"};
  reader.check_object(graph, "graph", keys,
                      "an object with resolve_every, robust, robust_scale, max_iterations");
  if (const json* every = find(graph, "resolve_every")) {
    out->resolve_every =
        reader.integer(*every, "graph.resolve_every",
                       "an integer from 0 (solve only at the end) to 1000000 steps", 0, 1000000);
  }
  if (const json* robust = find(graph, "robust")) {
    const std::string expected = "\"none\", \"huber\" or \"cauchy\"";
    const std::string name = reader.string(*robust, "graph.robust", expected);
    if (name == "none") {
      out->loss = GraphParams::Loss::kNone;
    } else if (name == "huber") {
      out->loss = GraphParams::Loss::kHuber;
    } else if (name == "cauchy") {
      out->loss = GraphParams::Loss::kCauchy;
    } else {
      reader.fail("graph.robust", expected, *robust);
    }
  }
  if (const json* scale = find(graph, "robust_scale")) {
    out->loss_scale =
        reader.number(*scale, "graph.robust_scale", "a number > 0 (standard deviations)",
                      [](double x) { return std::isfinite(x) && x > 0.0; });
  }
  if (const json* iterations = find(graph, "max_iterations")) {
    out->max_iterations =
        reader.integer(*iterations, "graph.max_iterations", "an integer from 1 to 10000", 1, 10000);
  }
}
}  // namespace slamlab::scenario_input
