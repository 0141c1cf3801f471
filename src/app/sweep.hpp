#pragma once

// `slamlab sweep`: a scenario's keys varied over lists or ranges of values (one key, or a
// grid of two), every cell a Monte Carlo series of the same seeds. The result files are
// made from a SweepResult alone, so one process and merged shards write the same bytes.

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "app/montecarlo_output.hpp"
#include "metrics/metrics.hpp"

namespace slamlab {

// One --vary KEY=VALUES.
struct VaryKey {
  std::string key;                     // a JSON path into the scenario: sensor.noise_std[0]
  std::vector<nlohmann::json> values;  // numbers (integers where written so), else text
  bool log_spaced = false;             // log:a:b:n, or a list of positive values in one ratio
};
// Parses KEY=VALUES: a,b,c | start:stop:count | log:start:stop:count (count >= 2, both ends
// included). A UsageError naming the --vary argument for anything malformed.
VaryKey parse_vary(const std::string& argument);

// The document at path with the key set to value; a UsageError naming the key when the path
// cannot be followed (an index past a list's end, a name inside a number, ...). Keys the
// document lacks are added, for the scenario loader to accept or refuse.
void set_json_path(nlohmann::ordered_json* document, const std::string& key,
                   const nlohmann::json& value);

struct SweepSetup {
  MonteCarloSetup base;  // runs, first seed, scenario name, mode, command line
  std::vector<VaryKey> keys;
  int cell_count() const;
  // The values of a cell, one per key; the first key varies slowest.
  std::vector<nlohmann::json> cell_values(int cell) const;
};
nlohmann::json sweep_setup_json(const SweepSetup& setup);
SweepSetup sweep_setup_from_json(const nlohmann::json& j);  // UsageError when malformed

struct SweepResult {
  SweepSetup setup;
  std::vector<std::vector<std::vector<FilterMetrics>>> runs;  // [cell][run, in seed order]
};

// Everything a sweep writes, into dir (created): sweep.json, sweep.csv, sweep_runtime.csv,
// plots/ (PNG, SVG and PDF) and sweep_report.html. Throws std::runtime_error when something
// cannot be written.
void write_sweep_outputs(const SweepResult& result, const std::string& dir);
// The names write_sweep_outputs writes at the top of the folder (plots/ aside).
bool is_sweep_output(const std::string& relative_path);
void print_sweep_summary(const SweepResult& result);

}  // namespace slamlab
