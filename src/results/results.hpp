#pragma once

#include <string>
#include <vector>

#include "metrics/metrics.hpp"
#include "record/number_text.hpp"  // format_double, for the writers and their callers
#include "record/run_record.hpp"

namespace slamlab {

// Writes text to path through a temporary file in the same folder and a rename, so a
// reader never sees a half-written file. Throws std::runtime_error naming the path.
void write_file_atomically(const std::string& path, const std::string& contents);

// The machine-readable results of one run (shared/spec/cli.md).
std::string metrics_json(const RunRecord& record, const std::vector<FilterMetrics>& metrics);
std::string landmarks_csv(const std::vector<FilterMetrics>& metrics);
std::string trajectory_csv(const RunRecord& record, const std::vector<FilterMetrics>& metrics);

// metrics.json, landmarks.csv and trajectory.csv into out_dir (created if missing).
void write_results(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                   const std::string& out_dir);

}  // namespace slamlab
