#pragma once

#include <cstdint>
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

// The report's table of inputs: every quantity the run was given.
std::vector<std::pair<std::string, std::string>> scenario_parameters(const Scenario& s);

// out/<name> unless given.
std::string output_dir_for(const Scenario& s, const std::string& requested);

}  // namespace slamlab
