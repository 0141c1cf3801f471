#pragma once

#include <string>
#include <vector>

#include "metrics/metrics.hpp"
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

// Numbers as text: shortest form that reads back to the same double ("%.17g" trimmed),
// so CSV and JSON carry the values bit for bit.
std::string format_double(double value);

}  // namespace slamlab
