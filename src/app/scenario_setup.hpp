#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "record/run_record.hpp"
#include "scenario/scenario.hpp"

namespace slamlab {

// Loads a scenario and applies the command line's --filters and --seed; throws
// ScenarioError / UsageError for bad input, before anything is written.
Scenario load_with_overrides(const std::string& path, const std::vector<std::string>& filters,
                             const std::optional<std::uint64_t>& seed);
// The same overrides, with the same checks, on a scenario already loaded (from a file or a
// text); the messages name the filter list as filters_key.
void apply_overrides(Scenario* s, const std::vector<std::string>& filters,
                     const std::optional<std::uint64_t>& seed,
                     const std::string& filters_key = "--filters");

// The report's table of inputs: every quantity the run was given.
std::vector<std::pair<std::string, std::string>> scenario_parameters(const Scenario& s);

// Simulates the scenario and runs its filters, as `slamlab run` does: the record with the
// scenario's name, description and parameter table (the command line is the caller's). The
// landmark snapshots are kept every frame_interval(steps, every_steps) steps, which is
// returned in *snapshot_every; progress may be empty.
RunRecord simulate_and_estimate(const Scenario& s, int every_steps,
                                const std::function<void(int done, int total)>& progress,
                                int* snapshot_every);

// out/<name> unless given.
std::string output_dir_for(const Scenario& s, const std::string& requested);

}  // namespace slamlab
