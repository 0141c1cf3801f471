#pragma once

// Monte Carlo work as items (one seed of one scenario each), run on threads or split into
// shards, and the result files made from the items' metrics alone: one process, or the
// parts of N shards merged, go through the same functions and give the same bytes.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "app/progress.hpp"
#include "metrics/metrics.hpp"
#include "metrics/montecarlo.hpp"
#include "scenario/scenario.hpp"

namespace slamlab {

// One run of a series: `slamlab run --no-frames` without writing; the metrics keep what the
// summaries read (no landmark table).
std::vector<FilterMetrics> monte_carlo_run(const Scenario& scenario, std::uint64_t seed);

// Calls work(i) for every i of `items` that `shard` takes, on up to `jobs` threads. Each
// item writes its own slot, so the results do not depend on jobs or on the order of work.
void for_each_item(const std::vector<long>& items, int jobs, ProgressMode progress,
                   const std::string& label, const std::function<void(long item)>& work);

// K of N (1-based): the items i < count with i % N == K - 1.
struct Shard {
  int index = 1;  // K
  int count = 1;  // N
};
Shard parse_shard(const std::string& text);  // "K/N"; UsageError naming --shard otherwise
std::vector<long> shard_items(long count, const Shard& shard);

// What names a series of runs in its result files.
struct MonteCarloSetup {
  std::string scenario;
  std::string mode;
  int runs = 0;
  std::uint64_t first_seed = 0;
  std::string command_line;
  std::string description;  // the scenario's, for the report
  double dt_s = 0.0;        // the report plots NEES against step * dt_s
};

// The montecarlo.json block of one filter.
nlohmann::ordered_json monte_carlo_filter_json(const MonteCarloFilterSummary& s);

// montecarlo.json and montecarlo_nees.csv (name, bytes) of runs given in seed order.
std::vector<std::pair<std::string, std::string>> monte_carlo_files(
    const MonteCarloSetup& setup, const std::vector<std::vector<FilterMetrics>>& runs);
// The files of a series into dir (which exists): monte_carlo_files, and the Monte Carlo
// report drawn from the same summary (render/montecarlo_report.hpp). One process and a merge
// both write through this, so they give the same bytes.
void write_monte_carlo_outputs(const MonteCarloSetup& setup,
                               const std::vector<std::vector<FilterMetrics>>& runs,
                               const std::string& dir);
// Whether a file of a folder (relative path) is one write_monte_carlo_outputs writes: the
// files a new series replaces; the others (a run's results in the same folder) stay.
bool is_monte_carlo_output(const std::string& relative);
// The setup as a part file stores it, and back (UsageError naming where when malformed).
nlohmann::json monte_carlo_setup_json(const MonteCarloSetup& setup);
MonteCarloSetup monte_carlo_setup_from_json(const nlohmann::json& j, const std::string& where);
// The summary lines printed after the files are written.
void print_monte_carlo_summary(const std::vector<std::vector<FilterMetrics>>& runs);

// Exactly what the summaries read of a run's metrics, as JSON (NaN NEES steps as null), so
// that a part file gives back the same doubles.
nlohmann::json sample_json(const std::vector<FilterMetrics>& run);
// The inverse; throws UsageError naming `where` for a malformed record.
std::vector<FilterMetrics> sample_from_json(const nlohmann::json& j, const std::string& where);

// FNV-1a, 64 bits, as 16 hex digits: the identity of a scenario and its overrides.
std::string identity_hash(const std::string& text);
// The scenario's identity text: its parsed document in canonical form (keys sorted) and the
// overrides given on the command line.
std::string scenario_identity_text(const Scenario& scenario);

// A part file: the work's kind ("montecarlo" or "sweep"), identity, shard and the records
// of its items (item index -> sample_json), with the setup needed to write the files.
nlohmann::json make_part(const std::string& kind, const std::string& identity, const Shard& shard,
                         long items, const nlohmann::json& setup,
                         const std::vector<std::pair<long, nlohmann::json>>& records);
std::string part_file_name(const std::string& kind, const Shard& shard);
// Where a shard writes its part: part_file_name in out_dir, which it creates (a UsageError
// naming --out when it cannot). Shards may share the folder: each writes only its own file.
std::string part_path(const std::string& out_dir, const std::string& kind, const Shard& shard);

}  // namespace slamlab
